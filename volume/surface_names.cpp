#include "volume/surface_names.h"

#include <algorithm>

#include "core/errors.h"

namespace arbor {

std::string surface_name(int32_t id, int32_t inlet_id) {
  if (id == 1) return "wall";
  if (id == inlet_id) return "inlet";
  return "outlet_" + std::to_string(id);
}

void check_inlet_id(const std::vector<int32_t>& ids, int32_t inlet_id, const std::string& where) {
  if (inlet_id == -1) return;
  if (inlet_id == 1)
    throw InvalidInput(where + ": inlet id 1 is the wall; the inlet must be an outlet id (2..)");
  if (!std::binary_search(ids.begin(), ids.end(), inlet_id)) {
    std::string list;
    for (int32_t id : ids) list += (list.empty() ? "" : ", ") + std::to_string(id);
    throw InvalidInput(where + ": inlet id " + std::to_string(inlet_id) +
                       " is not a boundary id of the mesh (ids: " + list + ")");
  }
}

}  // namespace arbor
