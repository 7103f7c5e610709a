#include "outlets/plan_cuts.h"

#include "core/errors.h"

namespace arbor {

CutPlan plan_cuts(const TriMesh& mesh, const std::vector<Tip>& tips,
                  const std::vector<OpenEnd>& open_ends) {
  CutPlan plan;
  for (size_t e = 0; e < open_ends.size(); ++e) {
    plan.cuts.push_back(open_ends[e].cut);
    plan.tip_of_cut.push_back(-1 - static_cast<int32_t>(e));
  }
  for (size_t i = 0; i < tips.size(); ++i) {
    const Tip& t = tips[i];
    bool at_cap = false, at_open_end = false;
    for (int32_t tri : t.triangles) {
      if (tri < 0 || tri >= mesh.num_triangles())
        throw InvalidInput("plan_cuts: tip " + std::to_string(i) + " names triangle " +
                           std::to_string(tri) + " of a surface with " +
                           std::to_string(mesh.num_triangles()));
      if (!mesh.has_labels()) continue;
      at_cap = at_cap || mesh.face_labels[tri] >= 2;
      at_open_end = at_open_end || mesh.face_labels[tri] == kHoleFanLabel;
    }
    if (at_open_end) {
      ++plan.tips_at_open_ends;
      continue;
    }
    if (at_cap) {
      ++plan.tips_at_caps;
      continue;
    }
    plan.cuts.push_back({t.center, t.normal, t.radius});
    plan.tip_of_cut.push_back(static_cast<int32_t>(i));
  }
  return plan;
}

size_t inlet_cut(const CutPlan& plan, const std::optional<Vec3>& inlet) {
  size_t best = 0;
  for (size_t i = 1; i < plan.cuts.size(); ++i) {
    const bool nearer =
        inlet && (plan.cuts[i].point - *inlet).norm() < (plan.cuts[best].point - *inlet).norm();
    const bool larger = !inlet && plan.cuts[i].radius > plan.cuts[best].radius;
    if (nearer || larger) best = i;
  }
  return best;
}

}  // namespace arbor
