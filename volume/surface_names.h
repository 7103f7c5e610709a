// Names of the boundary groups shared by the Gmsh and SimVascular writers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace arbor {

/// "wall" for id 1, "inlet" for inlet_id, "outlet_<id>" otherwise.
std::string surface_name(int32_t id, int32_t inlet_id);

/// Throws InvalidInput naming `where` unless inlet_id is -1 or one of `ids` other than 1
/// (the wall). `ids` sorted.
void check_inlet_id(const std::vector<int32_t>& ids, int32_t inlet_id, const std::string& where);

}  // namespace arbor
