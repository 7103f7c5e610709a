// Truncation (truncate_surface, outlets/truncate.h): the run over all cuts (loops, then
// the tip and the planar rim of each), the band next to each rim handed to remesh_band,
// and the compaction of the result into a new mesh.
#include "outlets/truncate.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "outlets/truncator.h"

namespace arbor {

namespace detail {

Truncator::Truncator(const TriMesh& m, const Topology& topo, const TruncateParams& p)
    : mesh_(m), topo_(topo), params_(p) {
  const int32_t nt = m.num_triangles(), nv = m.num_vertices();
  trace_stamp_.assign(nt, -1);
  loop_owner_.assign(nt, -1);
  flood_stamp_.assign(nt, -1);
  loop_index_.assign(nt, -1);
  fan_stamp_.assign(nt, -1);
  fan_taken_by_.assign(nt, -1);
  removed_.assign(nt, 0);
  vertex_owner_.assign(nv, -1);
  vertex_class_.assign(nv, kKept);
  best_move_fraction_.assign(nv, 0.0);
  best_move_crossing_.assign(nv, -1);
  positions_ = m.points;
}

// ---------------------------------------------------------------------------------------
// Bands. Each rim's band (its cut triangles plus band_rings rings of the kept wall) is
// copied into band_ (local numbering), remeshed there by remesh_band, and written back:
// the band's changed triangles are dropped and their new versions appended before the
// compaction. Vertices of the band with a triangle outside it are frozen by remesh_band,
// so nothing outside the band changes.

int32_t Truncator::band_local(int32_t g) {
  if (band_local_id_[g] < 0) {
    band_local_id_[g] = static_cast<int32_t>(band_global_.size());
    band_global_.push_back(g);
    band_.points.push_back(combined_position(g));
  }
  return band_local_id_[g];
}

void Truncator::band_add_triangle(const Tri& f, int32_t label, int32_t source) {
  band_.triangles.push_back({band_local(f[0]), band_local(f[1]), band_local(f[2])});
  band_.labels.push_back(label);
  band_source_.push_back(source);
}

bool Truncator::improve_band(int32_t a, const CutPlane& cut) {
  band_.plane_point = cut.point;
  band_.plane_normal = cut.normal;
  band_global_.clear(), band_.points.clear(), band_.triangles.clear(), band_.labels.clear();
  band_source_.clear();
  const int32_t nv = mesh_.num_vertices();
  for (int32_t g : rims_[a]) band_local(g);
  for (int32_t q = rim_tris_begin_[a]; q < rim_tris_end_[a]; ++q)
    if (!new_dead_[q]) band_add_triangle(new_tris_[q], new_labels_[q], -1 - q);
  // Rings of kept input triangles around the band's input vertices.
  size_t f0 = 0;
  for (int ring = 0; ring < params_.band_rings; ++ring) {
    const size_t f1 = band_global_.size();
    for (size_t v = f0; v < f1; ++v) {
      const int32_t g = band_global_[v];
      if (g >= nv) continue;
      for_each_outgoing(mesh_, topo_, g, [&](int32_t h) {
        const int32_t t = he_face(h);
        if (removed_[t] || band_stamp_[t] == a) return;
        band_stamp_[t] = a;
        band_add_triangle(mesh_.triangles[t], mesh_.has_labels() ? mesh_.face_labels[t] : 1, t);
      });
    }
    f0 = f1;
  }
  const size_t n_in = band_global_.size();
  band_.on_other_rim.assign(n_in, 0);
  for (size_t v = 0; v < n_in; ++v)
    if (rim_owner_[band_global_[v]] >= 0 && rim_owner_[band_global_[v]] != a)
      band_.on_other_rim[v] = 1;
  band_.rim.clear();
  for (int32_t g : rims_[a]) band_.rim.push_back(band_local_id_[g]);
  const bool changed = remesh_band(band_, params_.band) > 0;
  if (changed) {
    // Only the triangles that changed (rewritten, or a vertex moved) are replaced: the
    // others stay where they are in the mesh (memory order for the later passes).
    for (size_t t = 0; t < band_source_.size(); ++t) {
      if (!band_.triangle_changed[t]) continue;
      if (band_source_[t] >= 0)
        removed_[band_source_[t]] = 1;
      else
        new_dead_[-1 - band_source_[t]] = 1;
    }
    band_global_.resize(band_.points.size(), -1);
    for (size_t v = 0; v < band_global_.size(); ++v)
      if (band_global_[v] < 0 && !band_.vertex_removed[v]) {
        band_global_[v] = nv + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(band_.points[v]);
      }
    for (size_t t = 0; t < band_.triangles.size(); ++t) {
      if (band_.triangle_removed[t] || !band_.triangle_changed[t]) continue;
      const Tri& f = band_.triangles[t];
      new_tris_.push_back({band_global_[f[0]], band_global_[f[1]], band_global_[f[2]]});
      new_labels_.push_back(band_.labels[t]);
      new_dead_.push_back(0);
    }
    for (size_t v = 0; v < band_global_.size(); ++v) {
      if (band_.vertex_removed[v] || band_.frozen[v]) continue;
      const int32_t g = band_global_[v];
      if (g < nv)
        positions_[g] = band_.points[v];
      else
        new_points_[g - nv] = band_.points[v];
    }
    rims_[a].clear();
    for (int32_t v : band_.rim) rims_[a].push_back(band_global_[v]);
  }
  for (int32_t g : band_global_)
    if (g >= 0 && static_cast<size_t>(g) < band_local_id_.size()) band_local_id_[g] = -1;
  return changed;
}

void Truncator::improve_bands(const std::vector<CutPlane>& cuts) {
  if (params_.band.passes <= 0 || rims_.empty()) return;
  const int32_t nall = mesh_.num_vertices() + static_cast<int32_t>(new_points_.size());
  band_local_id_.assign(nall, -1);
  rim_owner_.assign(nall, -1);
  for (size_t a = 0; a < rims_.size(); ++a)
    for (int32_t g : rims_[a]) rim_owner_[g] = static_cast<int32_t>(a);
  band_stamp_.assign(mesh_.num_triangles(), -1);
  for (size_t a = 0; a < rims_.size(); ++a)
    if (cuts[accepted_[a]].improve_band) improve_band(static_cast<int32_t>(a), cuts[accepted_[a]]);
}

CutResult Truncator::run(const std::vector<CutPlane>& cuts_in) {
  const int32_t nc = static_cast<int32_t>(cuts_in.size());
  std::vector<CutPlane> cuts = cuts_in;
  for (int32_t k = 0; k < nc; ++k) {
    CutPlane& c = cuts[k];
    const std::string where = "truncate_surface: cut " + std::to_string(k);
    if (!c.point.allFinite()) throw InvalidInput(where + ": the point is not finite");
    if (!c.normal.allFinite() || c.normal.norm() == 0.0)
      throw InvalidInput(where + ": the normal is zero or not finite");
    if (!(c.radius > 0.0) || !std::isfinite(c.radius))
      throw InvalidInput(where + ": the radius must be positive, got " + std::to_string(c.radius));
    c.normal.normalize();
  }
  // One pass over the mesh shared by all cuts: edge lengths and the vertex grid.
  double sum = 0.0, lmax = 0.0;
  for (const Tri& f : mesh_.triangles)
    for (int i = 0; i < 3; ++i) {
      const double l = (mesh_.points[f[i]] - mesh_.points[f[(i + 1) % 3]]).norm();
      sum += l;
      lmax = std::max(lmax, l);
    }
  const double mean_edge = sum / std::max<size_t>(1, 3 * mesh_.triangles.size());
  double cell = 1.5 * mean_edge;
  if (nc > 0) {
    std::vector<double> r(nc);
    for (int32_t k = 0; k < nc; ++k) r[k] = cuts[k].radius;
    std::nth_element(r.begin(), r.begin() + nc / 2, r.end());
    cell = std::max(cell, 0.5 * r[nc / 2]);
  }
  if (!(cell > 0.0)) cell = 1.0;
  vertex_grid_ = build_vertex_grid(mesh_, cell);
  slab_half_width_ = lmax;

  loop_begin_.assign(nc, 0);
  loop_end_.assign(nc, 0);
  std::vector<char> status(nc, 0);  // 1 = loop found and free of conflicts
  auto reject = [&](int32_t k, const std::string& why) {
    rejected_.push_back("cut " + std::to_string(k) + " at " + format_point(cuts[k].point) + ": " +
                        why);
    rejected_index_.push_back(k);
    rejected_reason_.push_back(why);
  };
  std::vector<std::string> reasons(nc);
  // Phase 1: the loop of every cut, and conflicts between loops.
  for (int32_t k = 0; k < nc; ++k) {
    plane_point_ = cuts[k].point, plane_normal_ = cuts[k].normal;
    std::string why;
    if (!find_loop(k, cuts[k], why)) {
      reasons[k] = why;
      continue;
    }
    int32_t other = -1;
    for (int32_t q = loop_begin_[k]; q < loop_end_[k] && other < 0; ++q) {
      const int32_t t = he_face(loop_half_edges_[q]);
      if (loop_owner_[t] >= 0) other = loop_owner_[t];
      for (int32_t v : mesh_.triangles[t])
        if (vertex_owner_[v] >= 0) other = vertex_owner_[v];
    }
    if (other >= 0) {
      reasons[k] = "its loop is too close to (shares triangles or vertices with) cut " +
                   std::to_string(other);
      continue;
    }
    for (int32_t q = loop_begin_[k]; q < loop_end_[k]; ++q) {
      const int32_t t = he_face(loop_half_edges_[q]);
      loop_owner_[t] = k;
      for (int32_t v : mesh_.triangles[t]) vertex_owner_[v] = k;
    }
    status[k] = 1;
  }
  // Phase 2: per cut, the removed region, then the planar rim.
  for (int32_t k = 0; k < nc; ++k) {
    if (!status[k]) continue;
    plane_point_ = cuts[k].point, plane_normal_ = cuts[k].normal;
    std::string why;
    if (!flood(k, cuts[k].radius, why) || !shape_rim(k, why)) {
      reasons[k] = why;
      status[k] = 0;
      continue;
    }
    // Commit: loop vertices' positions are in positions_ already; record new points, fragments.
    const int32_t m = static_cast<int32_t>(loop_tris_.size());
    std::vector<int32_t> xid(m, -1);
    auto ref_id = [&](int32_t r) {
      if (r >= 0) return r;
      const int32_t j = -r - 1;
      if (xid[j] < 0) {
        xid[j] = mesh_.num_vertices() + static_cast<int32_t>(new_points_.size());
        new_points_.push_back(crossing_points_[j]);
      }
      return xid[j];
    };
    rim_tris_begin_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (const auto& f : rim_fragments_) {
      new_tris_.push_back({ref_id(f[0]), ref_id(f[1]), ref_id(f[2])});
      new_labels_.push_back(mesh_.has_labels() ? mesh_.face_labels[f[3]] : 1);
      new_dead_.push_back(0);
    }
    rim_tris_end_.push_back(static_cast<int32_t>(new_tris_.size()));
    for (int32_t i = 0; i < m; ++i) removed_[loop_tris_[i]] = 1;
    for (int32_t t : taken_fan_tris_) removed_[t] = 1;
    std::vector<int32_t> rim;
    rim.reserve(rim_refs_.size());
    for (int32_t r : rim_refs_) rim.push_back(ref_id(r));
    rims_.push_back(std::move(rim));
    accepted_.push_back(k);
    for (int32_t t : removed_region_) removed_[t] = 1;
  }
  for (int32_t k = 0; k < nc; ++k)
    if (!status[k]) reject(k, reasons[k]);
  improve_bands(cuts);
  return compact();
}

CutResult Truncator::compact() {
  // Build the result as a new mesh: kept triangles, then the fragments; vertices
  // compacted in their original order, new points after them.
  const int32_t nv = mesh_.num_vertices(), nt = mesh_.num_triangles();
  const int32_t nall = nv + static_cast<int32_t>(new_points_.size());
  std::vector<int32_t> map(nall, -1);
  for (int32_t t = 0; t < nt; ++t)
    if (!removed_[t])
      for (int32_t v : mesh_.triangles[t]) map[v] = 0;
  for (size_t i = 0; i < new_tris_.size(); ++i)
    if (!new_dead_[i])
      for (int32_t v : new_tris_[i]) map[v] = 0;
  CutResult res;
  int32_t next = 0;
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] == 0) map[v] = next++;
  res.mesh.points.resize(next);
  for (int32_t v = 0; v < nall; ++v)
    if (map[v] >= 0) res.mesh.points[map[v]] = v < nv ? positions_[v] : new_points_[v - nv];
  res.mesh.triangles.reserve(nt + new_tris_.size());
  res.mesh.face_labels.reserve(nt + new_tris_.size());
  res.changed.reserve(nt + new_tris_.size());
  auto moved = [&](int32_t v) { return positions_[v] != mesh_.points[v]; };
  for (int32_t t = 0; t < nt; ++t) {
    if (removed_[t]) continue;
    const Tri& f = mesh_.triangles[t];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(mesh_.has_labels() ? mesh_.face_labels[t] : 1);
    res.changed.push_back(moved(f[0]) || moved(f[1]) || moved(f[2]));
  }
  for (size_t i = 0; i < new_tris_.size(); ++i) {
    if (new_dead_[i]) continue;
    const Tri& f = new_tris_[i];
    res.mesh.triangles.push_back({map[f[0]], map[f[1]], map[f[2]]});
    res.mesh.face_labels.push_back(new_labels_[i]);
    res.changed.push_back(1);
  }
  for (auto& rim : rims_)
    for (int32_t& v : rim) v = map[v];
  res.rims = std::move(rims_);
  res.accepted = std::move(accepted_);
  res.rejected = std::move(rejected_);
  res.rejected_index = std::move(rejected_index_);
  res.rejected_reason = std::move(rejected_reason_);
  return res;
}

}  // namespace detail

CutResult truncate_surface(const TriMesh& closed, const Topology& topo,
                           const std::vector<CutPlane>& cuts, const TruncateParams& p) {
  validate_mesh(closed, "truncate_surface");
  if (topo.opposite.size() != 3 * closed.triangles.size() ||
      topo.vertex_out.size() != closed.points.size())
    throw InvalidInput("truncate_surface: the topology does not belong to the surface (" +
                       std::to_string(topo.opposite.size()) + " half-edges for " +
                       std::to_string(closed.triangles.size()) + " triangles)");
  for (size_t h = 0; h < topo.opposite.size(); ++h)
    if (topo.opposite[h] < 0) {
      const int32_t v = he_origin(closed, static_cast<int32_t>(h));
      throw InvalidInput("truncate_surface: the surface is open at vertex " + std::to_string(v) +
                         " " + format_point(closed.points[v]));
    }
  const BandRemeshParams& b = p.band;
  if (p.band_rings < 0 || b.passes < 0)
    throw InvalidInput("truncate_surface: band_rings and band.passes must be >= 0, got " +
                       std::to_string(p.band_rings) + " and " + std::to_string(b.passes));
  if (!(b.rim_edge >= 0.0) || !(b.short_edge >= 0.0) || !(b.long_rim_edge > 2.0 * b.rim_edge))
    throw InvalidInput(
        "truncate_surface: band edge bounds must satisfy band.rim_edge >= 0, band.short_edge >= 0 "
        "and band.long_rim_edge > 2 band.rim_edge (got " +
        std::to_string(b.rim_edge) + ", " + std::to_string(b.short_edge) + ", " +
        std::to_string(b.long_rim_edge) + ")");
  for (const double deg :
       {b.good_angle_deg, b.work_below_deg, b.flip_normal_deg, b.normal_change_deg})
    if (!(deg > 0.0 && deg <= 90.0))
      throw InvalidInput("truncate_surface: band angles must be in (0, 90] degrees, got " +
                         std::to_string(deg));
  if (!(b.rim_turn_factor >= 0.0 && b.rim_turn_factor <= 10.0))
    throw InvalidInput("truncate_surface: band.rim_turn_factor must be in [0, 10], got " +
                       std::to_string(b.rim_turn_factor));
  detail::Truncator tr(closed, topo, p);
  return tr.run(cuts);
}

}  // namespace arbor