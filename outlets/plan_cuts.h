// From the tips found on a surface to the cuts to make: tips that are outlets already
// (caps of an earlier run) are kept as they are, not cut again.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/tri_mesh.h"
#include "outlets/find_outlets.h"
#include "outlets/open_ends.h"
#include "outlets/truncate.h"

namespace arbor {

struct CutPlan {
  std::vector<CutPlane> cuts;       ///< the cuts to make: the open ends' first, then the tips'
  std::vector<int32_t> tip_of_cut;  ///< per cut: its index in the tips, or −1 − e for open end e
  int32_t tips_at_caps = 0;         ///< tips whose region reaches a cap of the input
  int32_t tips_at_open_ends = 0;    ///< tips whose region reaches the fan of an open end
};

/// The cut of each open end (close_open_ends), then one cut per tip, except for a tip
/// whose region (Tip::triangles) holds a triangle labelled ≥ 2 or kHoleFanLabel: a cap of
/// an earlier run, or an open end, is that outlet already (so a rerun on its own output
/// cuts nothing again, whatever size the caps have). O(Σ tip regions).
/// Precondition: the tips were found on `mesh` (InvalidInput for a triangle out of range).
CutPlan plan_cuts(const TriMesh& mesh, const std::vector<Tip>& tips,
                  const std::vector<OpenEnd>& open_ends = {});

/// The cut that is the inlet when nothing is cut yet (tips only): the one whose centre is
/// nearest `inlet` when given, else the one of largest radius (the first on ties). 0 when
/// there are no cuts. O(cuts).
size_t inlet_cut(const CutPlan& plan, const std::optional<Vec3>& inlet);

}  // namespace arbor
