#include "volume/mesh_volume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/format.h"
#include "core/geometry.h"
#include "core/log.h"
#include "volume/boundary_slivers.h"
#include "volume/remesh.h"
#include "volume/sizing.h"
#include "volume/sliver.h"

namespace arbor {
namespace {

// The label of wall triangles the remesh keeps as they are (treated like a cap), restored
// to 1 afterwards.
constexpr int32_t kKeptWall = std::numeric_limits<int32_t>::max();

std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string count(double n) {
  if (n >= 1e6) return fmt(n / 1e6, "%.1f") + " M";
  if (n >= 1e3) return fmt(n / 1e3, "%.0f") + " k";
  return fmt(n, "%.0f");
}

}  // namespace

VolumeResult mesh_volume(const TriMesh& capped, const VolumeParams& p) {
  if (!(p.max_tets > 0)) throw InvalidInput("volume.max_tets: must be > 0");
  VolumeResult r;
  Stopwatch clock;
  SizingField sizing;
  const bool uniform = p.edge_length > 0;
  if (uniform) {
    sizing.edge.assign(capped.points.size(), p.edge_length);
  } else {
    StageLog log("volume: sizing from the local radius (h = r / " + fmt(p.sizing.cells_per_radius) +
                 ")");
    sizing = anatomy_sizing(capped, p.sizing);
    const auto [lo, hi] = std::minmax_element(sizing.radius.begin(), sizing.radius.end());
    const auto [hlo, hhi] = std::minmax_element(sizing.edge.begin(), sizing.edge.end());
    log.finish("radius " + fmt(*lo) + " … " + fmt(*hi) + " mm, h " + fmt(*hlo) + " … " + fmt(*hhi) +
               " mm");
  }
  r.seconds_sizing = clock.seconds();

  clock.restart();
  std::vector<double> sizes = sizing.edge;
  match_rims(capped, sizes, p.sizing.gradation);
  if (p.remesh) {
    StageLog log("volume: remesh the wall to size");
    // Remeshing may make walls that nearly touch cross (a thin ridge of a decimated model).
    // Then it is done again with the given wall kept as it is around each crossing, up to
    // kept_wall_retries times; if it still crosses, the whole given wall is meshed (when it
    // is itself free of crossings; otherwise TetGen's check below names it).
    const RemeshParams rp;
    TriMesh input = capped;  // its wall triangles near crossings relabelled kKeptWall
    std::vector<char> kept_vertex(capped.points.size(), 0);
    int input_crosses = -1;  // find_self_intersection(capped), once it is needed
    for (int attempt = 0;; ++attempt) {
      RemeshResult rm = remesh_wall(input, sizes, rp);
      const std::vector<TrianglePair> pairs = find_self_intersections(rm.mesh, "the remeshed wall");
      if (!pairs.empty() && input_crosses < 0)
        input_crosses = find_self_intersection(capped).found ? 1 : 0;
      if (pairs.empty() || input_crosses == 1) {
        for (int32_t& l : rm.mesh.face_labels)
          if (l == kKeptWall) l = 1;
        r.surface = std::move(rm.mesh);
        r.min_wall_angle_deg = rm.min_wall_angle_deg;
        sizes = std::move(rm.edge);
        r.remesh_kept_rounds = attempt;
        break;
      }
      SelfIntersection made;
      made.found = true;
      made.triangle_a = pairs[0].first, made.triangle_b = pairs[0].second;
      const Tri& f0 = rm.mesh.triangles[pairs[0].first];
      made.where = (rm.mesh.points[f0[0]] + rm.mesh.points[f0[1]] + rm.mesh.points[f0[2]]) / 3.0;
      if (attempt >= rp.kept_wall_retries || pairs.size() > 64) {
        log_warning("volume: " + describe_self_intersection(made, "the remeshed wall") +
                    (attempt > 0 ? " (also with the given wall kept around its crossings)"
                                 : std::string()) +
                    "; meshing the wall as it was given instead");
        r.remesh_fell_back = true;
        break;
      }
      // The input vertices within kept_wall_radius targets of a crossing triangle, then
      // every wall triangle with such a corner.
      std::vector<std::pair<Vec3, double>> balls;
      for (const auto& [ta, tb] : pairs)
        for (int32_t t : {ta, tb}) {
          const Tri& f = rm.mesh.triangles[t];
          const Vec3 c = (rm.mesh.points[f[0]] + rm.mesh.points[f[1]] + rm.mesh.points[f[2]]) / 3.0;
          const double rad =
              rp.kept_wall_radius * std::max({rm.edge[f[0]], rm.edge[f[1]], rm.edge[f[2]]});
          balls.emplace_back(c, rad * rad);
        }
      for (int32_t v = 0; v < input.num_vertices(); ++v)
        for (const auto& [c, rad2] : balls)
          if ((input.points[v] - c).squaredNorm() <= rad2) kept_vertex[v] = 1;
      for (int32_t t = 0; t < input.num_triangles(); ++t) {
        const Tri& f = input.triangles[t];
        if (input.face_labels[t] == 1 &&
            (kept_vertex[f[0]] || kept_vertex[f[1]] || kept_vertex[f[2]])) {
          input.face_labels[t] = kKeptWall;
          ++r.remesh_kept_triangles;
        }
      }
      log_info("volume: the remeshed wall crosses itself in " + std::to_string(pairs.size()) +
               " pairs of triangles near " + format_point(made.where) +
               "; remeshing it with the given wall kept there (" +
               std::to_string(r.remesh_kept_triangles) + " triangles)");
    }
    log.finish(std::to_string(capped.num_triangles()) + " → " +
               std::to_string(r.surface.num_triangles()) + " triangles, smallest wall angle " +
               fmt(r.min_wall_angle_deg, "%.1f") + " deg");
  }
  if (!p.remesh || r.remesh_fell_back) {
    r.surface = capped;
    r.min_wall_angle_deg = 180;
    for (int32_t t = 0; t < capped.num_triangles(); ++t)
      if (capped.face_labels.empty() || capped.face_labels[t] == 1)
        r.min_wall_angle_deg = std::min(r.min_wall_angle_deg, min_triangle_angle_deg(capped, t));
  }
  if (r.remesh_fell_back) {
    sizes = sizing.edge;
    match_rims(capped, sizes, p.sizing.gradation);
  }
  r.seconds_remesh = clock.seconds();
  const auto [hlo, hhi] = std::minmax_element(sizes.begin(), sizes.end());
  r.min_edge = *hlo, r.max_edge = *hhi;

  // The expected size of the run, before it starts.
  if (uniform) {
    r.expected_tets = estimate_tets_uniform(signed_volume(r.surface), p.edge_length);
  } else {
    r.expected_tets = estimate_tets(capped, sizing);
  }
  log_info("volume: expecting about " + count(r.expected_tets) + " tets (" +
           fmt(signed_volume(r.surface), "%.4g") + " mm3 at h = " + fmt(r.min_edge) + " … " +
           fmt(r.max_edge) + " mm)");
  if (r.expected_tets > p.max_tets)
    log_warning(
        "volume: about " + count(r.expected_tets) + " tets expected, more than volume.max_tets = " +
        count(p.max_tets) + "; this may take long and need much memory: " +
        (uniform ? std::string("raise volume.edge_length (or set it to 0 to size from the radius)")
                 : std::string("lower volume.cells_per_radius or raise volume.min_edge")));

  clock.restart();
  VolumeParams tp = p;
  r.mesh = tetrahedralize_surface(r.surface, tp, sizes, &r.face_neighbours);
  r.seconds_tetgen = clock.seconds();
  if (p.min_dihedral_deg > 0) {
    clock.restart();
    StageLog log("volume: sliver removal (interior vertices, target " + fmt(p.min_dihedral_deg) +
                 " deg)");
    SliverParams sp;
    sp.target_deg = p.min_dihedral_deg;
    const SliverResult s = improve_slivers(r.mesh, sp, &r.face_neighbours);
    r.slivers_before = s.bad_before, r.slivers_after = s.bad_after;
    log.finish(std::to_string(s.bad_before) + " → " + std::to_string(s.bad_after) + " tets below " +
               fmt(p.min_dihedral_deg) + " deg, " + std::to_string(s.non_orthogonal_before) +
               " → " + std::to_string(s.non_orthogonal_after) + " faces over " +
               fmt(sp.max_non_orthogonality_deg) + " deg non-orthogonality, " +
               std::to_string(s.moved) + " vertex moves");
    r.seconds_slivers = clock.seconds();
    if (s.bad_after > 0) {
      const auto& c = s.bad_by_boundary_corners;
      log_detail("volume: tets left below " + fmt(p.min_dihedral_deg) +
                 " deg with 0/1/2/3/4 corners on the surface: " + std::to_string(c[0]) + "/" +
                 std::to_string(c[1]) + "/" + std::to_string(c[2]) + "/" + std::to_string(c[3]) +
                 "/" + std::to_string(c[4]));
    }

    // Slivers with all four corners on the kept surface: refine the surface there, TetGen
    // again (only when there are some).
    clock.restart();
    SliverResult kept = s;
    r.boundary_slivers =
        remove_boundary_slivers(r.mesh, r.face_neighbours, r.surface, sizes, kept, p, sp);
    r.seconds_boundary_slivers = clock.seconds();
    r.slivers_after = kept.bad_after;
    const BoundarySliverResult& b = r.boundary_slivers;
    if (b.retries > 0)
      log_info(
          "volume: " + std::to_string(b.before) + " → " + std::to_string(b.after) +
          " tets with all corners on the surface below " + fmt(p.min_dihedral_deg) + " deg after " +
          std::to_string(b.retries) + " TetGen retries (" + std::to_string(b.roofs_flipped) +
          " surface edges flipped, " + std::to_string(b.edges_split) + " split; kept " +
          (b.kept_retry > 0 ? "retry " + std::to_string(b.kept_retry) : "the first mesh") + ")");
    if (kept.bad_after > 0)
      log_warning("volume: " + std::to_string(kept.bad_after) +
                  " tets keep a dihedral angle below " + fmt(p.min_dihedral_deg) +
                  " deg (see mesh-quality.json)");
    if (b.after > 0) {
      std::string where;
      const size_t shown = std::min<size_t>(b.remaining.size(), 5);
      for (size_t i = 0; i < shown; ++i)
        where += (i ? ", (" : "(") + fmt(b.remaining[i].x()) + ", " + fmt(b.remaining[i].y()) +
                 ", " + fmt(b.remaining[i].z()) + ")";
      if (b.remaining.size() > shown)
        where += " and " + std::to_string(b.remaining.size() - shown) + " more";
      log_warning("volume: " + std::to_string(b.after) +
                  " of them have all four corners on the surface" +
                  (b.retries > 0
                       ? " (" + std::to_string(b.retries) +
                             " retries on a locally flipped or refined surface did not remove them)"
                   : b.after > p.boundary_sliver_max
                       ? " (more than " + std::to_string(p.boundary_sliver_max) + ": not retried)"
                   : b.others_left > 0 ? " (not retried: " + std::to_string(b.others_left) +
                                             " other tets stay below the target anyway)"
                                       : std::string()) +
                  ", at " + where);
    }
  }
  return r;
}

}  // namespace arbor
