// Outlet ids and the outlet report (DESIGN.md §4 "Labels" and "Outlet report").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/tri_mesh.h"

namespace arbor {

/// One capped outlet, as written to OUTLETS.json.
struct OutletInfo {
  int32_t id = 0;          ///< 2 … N+1 (wall is 1)
  std::string role;        ///< "inlet" or "outlet"
  Vec3 center;             ///< area-weighted centroid of the cap
  Vec3 normal;             ///< outward unit normal of the cap
  double radius = 0.0;     ///< sqrt(area / π)
  double area = 0.0;       ///< cap area
  double perimeter = 0.0;  ///< length of the cap's border
};

/// Gives the caps their final ids and measures them. Cap k is the set of triangles with
/// label cap_labels[k]; every other triangle becomes wall (1). Ids 2…N+1 go by decreasing
/// cap area, ties (areas equal to 1e-9 relative) by centre coordinates rounded to
/// 1e-6 × bounding-box diagonal, compared lexicographically — so the same geometry gets
/// the same ids whatever the vertex and triangle order. Role "inlet" goes to the outlet
/// whose centre is nearest `inlet` or, without it, to the largest (id 2); the others are
/// "outlet". Returns the outlets ordered by id; relabels `capped` in place.
/// Preconditions (InvalidInput): capped has one label per triangle; cap labels are
/// distinct, different from 1, and each names at least one triangle. O(V + T).
std::vector<OutletInfo> order_and_label(TriMesh& capped, const std::vector<int32_t>& cap_labels,
                                        std::optional<Vec3> inlet = std::nullopt);

}  // namespace arbor
