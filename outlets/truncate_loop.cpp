// Truncation, the loop of each cut: the plane ∩ surface loop around the cut's point, and
// the tip beyond it flooded from the loop (part of truncate_surface, outlets/truncate.h).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry.h"
#include "core/plane_geometry.h"
#include "outlets/truncator.h"

namespace arbor::detail {

bool Truncator::find_loop(int32_t k, const CutPlane& cut, std::string& why) {
  const double rs = params_.loop_radius_factor * cut.radius + vertex_grid_.cell;
  const double rl = std::max(params_.trace_radius_factor, params_.loop_radius_factor) * cut.radius;
  const double slab = std::min(slab_half_width_, rs);
  const VertexGrid& g = vertex_grid_;
  const int64_t i0 = g.cell_of(plane_point_.x() - rs, g.origin.x(), g.nx),
                i1 = g.cell_of(plane_point_.x() + rs, g.origin.x(), g.nx);
  const int64_t j0 = g.cell_of(plane_point_.y() - rs, g.origin.y(), g.ny),
                j1 = g.cell_of(plane_point_.y() + rs, g.origin.y(), g.ny);
  const int64_t k0 = g.cell_of(plane_point_.z() - rs, g.origin.z(), g.nz),
                k1 = g.cell_of(plane_point_.z() + rs, g.origin.z(), g.nz);
  const double half_diag = 0.8661 * g.cell;
  candidate_half_edges_.clear();
  std::vector<std::array<int32_t, 2>> cands;  // [begin, end) in candidate_half_edges_
  int seeds = 0;
  for (int64_t kk = k0; kk <= k1; ++kk)
    for (int64_t jj = j0; jj <= j1; ++jj)
      for (int64_t ii = i0; ii <= i1; ++ii) {
        const Vec3 cc = g.origin + g.cell * Vec3(ii + 0.5, jj + 0.5, kk + 0.5);
        if (std::abs(plane_normal_.dot(cc - plane_point_)) > half_diag + slab) continue;
        if ((cc - plane_point_).norm() > half_diag + rs) continue;
        const int64_t cell = ii + g.nx * (jj + g.ny * kk);
        for (int32_t s = g.start[cell]; s < g.start[cell + 1]; ++s) {
          const int32_t v = g.items[s];
          if (topo_.vertex_out[v] < 0) continue;
          const double dv = height(v);
          if (std::abs(dv) > slab || (mesh_.points[v] - plane_point_).norm() > rs) continue;
          for_each_outgoing(mesh_, topo_, v, [&](int32_t h) {
            if (beyond(he_target(mesh_, h)) == (dv > 0.0)) return;
            const int32_t t0 = he_face(h);
            if (trace_stamp_[t0] == k) return;
            ++seeds;
            // Trace the loop through t0; stop beyond rl or on a triangle an aborted
            // trace of this cut already visited.
            const int32_t begin = static_cast<int32_t>(candidate_half_edges_.size());
            int32_t t = t0;
            bool ok = false;
            for (;;) {
              if (trace_stamp_[t] == k) break;
              trace_stamp_[t] = k;
              const int32_t e = exit_half_edge(t);
              if (e < 0) break;
              if ((crossing_point(e) - plane_point_).norm() > rl) break;
              candidate_half_edges_.push_back(e);
              const int32_t o = topo_.opposite[e];
              if (o < 0) break;
              t = he_face(o);
              if (t == t0) {
                ok = true;
                break;
              }
            }
            if (ok)
              cands.push_back({begin, static_cast<int32_t>(candidate_half_edges_.size())});
            else
              candidate_half_edges_.resize(begin);
          });
        }
      }
  if (seeds == 0) {
    why = "the plane does not meet the surface within " + std::to_string(rs) + " of the point";
    return false;
  }
  Vec3 e1, e2;
  plane_basis(plane_normal_, e1, e2);
  int best = -1;
  double best_max = 1e300;
  for (size_t ci = 0; ci < cands.size(); ++ci) {
    const auto [b, e] = cands[ci];
    double wind = 0.0, dmin = 1e300, dsum = 0.0;
    Eigen::Vector2d prev;
    for (int32_t q = b; q <= e; ++q) {
      const Vec3 x = crossing_point(candidate_half_edges_[q == e ? b : q]) - plane_point_;
      const Eigen::Vector2d cur(e1.dot(x), e2.dot(x));
      if (q > b) wind += std::atan2(prev.x() * cur.y() - prev.y() * cur.x(), prev.dot(cur));
      prev = cur;
      dmin = std::min(dmin, x.norm());
      if (q > b) dsum += x.norm();
    }
    if (std::abs(wind) < M_PI || dmin > params_.loop_radius_factor * cut.radius) continue;
    // Of the loops around the point, the one whose mean distance is nearest the radius.
    const double score = std::abs(dsum / (e - b) - cut.radius);
    if (score < best_max) best_max = score, best = static_cast<int>(ci);
  }
  if (best < 0) {
    why = "no loop of the plane with the surface encircles the point within " +
          std::to_string(params_.loop_radius_factor) + " radii (" + std::to_string(cands.size()) +
          " closed loops nearby)";
    return false;
  }
  loop_begin_[k] = static_cast<int32_t>(loop_half_edges_.size());
  loop_half_edges_.insert(loop_half_edges_.end(), candidate_half_edges_.begin() + cands[best][0],
                          candidate_half_edges_.begin() + cands[best][1]);
  loop_end_[k] = static_cast<int32_t>(loop_half_edges_.size());
  return true;
}

bool Truncator::flood(int32_t k, double radius, std::string& why) {
  const int32_t sr = 2 * k, sk = 2 * k + 1;  // stamps of the removed and kept floods
  removed_queue_.clear();
  kept_queue_.clear();
  auto visit = [&](int32_t nb, bool removed_side) -> int {
    if (loop_owner_[nb] == k) return 0;
    const int32_t mine = removed_side ? sr : sk, other = removed_side ? sk : sr;
    if (flood_stamp_[nb] == mine) return 0;
    if (flood_stamp_[nb] == other) return 1;  // both sides meet: the loop does not separate
    if (removed_side && loop_owner_[nb] >= 0) return 2 + loop_owner_[nb];
    flood_stamp_[nb] = mine;
    (removed_side ? removed_queue_ : kept_queue_).push_back(nb);
    return 0;
  };
  auto fail = [&](int code) {
    if (code == 1)
      why = "the loop does not separate the surface (a handle or a second crossing of the tube)";
    else
      why = "the part beyond the plane contains cut " + std::to_string(code - 2);
    return false;
  };
  for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q) {
    const int32_t t = he_face(loop_half_edges_[q]);
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      const bool sa = beyond(he_origin(mesh_, h)), sb = beyond(he_target(mesh_, h));
      if (sa != sb) continue;
      const int32_t o = topo_.opposite[h];
      if (o < 0) continue;
      if (const int code = visit(he_face(o), sa)) return fail(code);
    }
  }
  // A tip is at most a hemisphere-capped tube of max_tip_length radii: its area bounds
  // the removed part (and the cost of a plane that would cut off a whole branch).
  const double max_area = (2.0 + 2.0 * params_.max_tip_length) * M_PI * radius * radius;
  double area = 0.0;
  size_t hr = 0, hk = 0;
  for (;;) {
    if (hr == removed_queue_.size()) break;
    if (params_.max_tip_length > 0.0 && area > max_area) {
      std::ostringstream os;
      os << "the part beyond the plane is larger than a tip (area above " << max_area
         << ", a tube of " << params_.max_tip_length << " radii: a junction or a whole branch?)";
      why = os.str();
      return false;
    }
    area += triangle_area(mesh_, removed_queue_[hr]);
    if (hk == kept_queue_.size()) {
      why =
          "the part beyond the plane is larger than the part kept (normal pointing the wrong way?)";
      return false;
    }
    for (int side_i = 0; side_i < 2; ++side_i) {
      const bool rem = side_i == 0;
      const int32_t t = rem ? removed_queue_[hr++] : kept_queue_[hk++];
      for (int i = 0; i < 3; ++i) {
        const int32_t o = topo_.opposite[3 * t + i];
        if (o < 0) continue;
        if (const int code = visit(he_face(o), rem)) return fail(code);
      }
    }
  }
  // Caps of an earlier run (labels >= 2) are outlets already: never cut or removed.
  if (mesh_.has_labels()) {
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q)
      if (mesh_.face_labels[he_face(loop_half_edges_[q])] >= 2) {
        why = "the plane cuts the cap labelled " +
              std::to_string(mesh_.face_labels[he_face(loop_half_edges_[q])]) + " of the input";
        return false;
      }
    for (int32_t t : removed_queue_)
      if (mesh_.face_labels[t] >= 2) {
        why = "the part beyond the plane holds the cap labelled " +
              std::to_string(mesh_.face_labels[t]) + " of the input";
        return false;
      }
  }
  removed_region_ = removed_queue_;
  return true;
}

}  // namespace arbor::detail
