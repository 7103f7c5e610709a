#include "outlets/outlet_stage.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/orientation.h"
#include "core/select.h"
#include "outlets/refine_coarse.h"
#include "outlets/search_smoothing.h"

namespace arbor {
namespace {

// refine_coarse_regions with the rounding kept where it makes the surface cross nothing
// (vessels that nearly touch): the new points near each crossing the rounding makes are put
// at their edges' midpoints, for up to three rounds while the crossings change (a fixed
// point: the input crosses itself there); only when more crossings remain than without any
// rounding, or too many to treat one by one, is the whole surface refined without rounding
// (with a warning in `r`). Crossings the input has already (a decimated model can cross
// itself) are no reason to drop the rounding. Fills r.refined.
TriMesh refine_without_crossings(const TriMesh& mesh, const Topology& topo, RefineCoarseParams rp,
                                 const std::string& what, OutletStageResult& r) {
  TriMesh refined = refine_coarse_regions(mesh, topo, rp, &r.refined);
  if (r.refined.levels == 0) return refined;
  auto crossings = [&](const TriMesh& x) {  // among the triangles with a new vertex
    std::vector<char> focus(x.triangles.size(), 0);
    for (int32_t t = 0; t < x.num_triangles(); ++t)
      for (int32_t v : x.triangles[t]) focus[t] = focus[t] || v >= mesh.num_vertices();
    return find_self_intersections_near(x, focus, what + " refined");
  };
  std::vector<TrianglePair> cross = crossings(refined);
  for (int round = 0; round < 3 && !cross.empty() && cross.size() <= 256; ++round) {
    for (const auto& [ta, tb] : cross)
      for (int32_t t : {ta, tb}) {
        const Tri& f = refined.triangles[t];
        const Vec3 c = (refined.points[f[0]] + refined.points[f[1]] + refined.points[f[2]]) / 3.0;
        double reach = 0;
        for (int32_t v : f) reach = std::max(reach, (refined.points[v] - c).norm());
        rp.straight_near.emplace_back(c, 3.0 * reach);
      }
    refined = refine_coarse_regions(mesh, topo, rp, &r.refined);
    std::vector<TrianglePair> next = crossings(refined);
    const bool fixed_point = next == cross;  // more rounds would add the same balls
    cross = std::move(next);
    if (fixed_point) break;
  }
  if (cross.empty()) return refined;
  RefineCoarseParams straight = rp;
  straight.curved = false;
  RefineCoarseReport straight_report;
  TriMesh unrounded = refine_coarse_regions(mesh, topo, straight, &straight_report);
  if (!(crossings(unrounded).size() < cross.size())) return refined;
  r.refined = straight_report;
  r.warnings.push_back(what +
                       ": rounding the coarse tubes would make the surface cross itself; "
                       "refined without rounding");
  return unrounded;
}

// Leaves out the components under `share` of the largest one's area (islands of label noise
// beside a tree, a cavity inside it), with a warning in `r` naming the largest five by
// position; the largest component always stays.
void leave_out_islands(TriMesh& mesh, Topology& topo, double share, const std::string& what,
                       OutletStageResult& r) {
  if (!(share > 0)) return;
  const Components comp = connected_components(mesh, topo);
  if (comp.count <= 1) return;
  const std::vector<ComponentSize> sizes = component_sizes(mesh, comp);
  double largest = 0;
  for (const ComponentSize& s : sizes) largest = std::max(largest, s.area);
  std::vector<int32_t> out;
  std::vector<char> small(comp.count, 0);
  for (int32_t i = 0; i < comp.count; ++i)
    if (sizes[i].area < share * largest) small[i] = 1, out.push_back(i);
  if (out.empty()) return;
  std::vector<char> keep(mesh.triangles.size());
  for (size_t t = 0; t < keep.size(); ++t) keep[t] = !small[comp.face_component[t]];
  std::stable_sort(out.begin(), out.end(),
                   [&](int32_t a, int32_t b) { return sizes[a].area > sizes[b].area; });
  for (int32_t i : out) r.islands.push_back(sizes[i]);
  mesh = select_triangles(mesh, keep);
  topo = build_topology(mesh);
  std::ostringstream os;
  os.precision(3);
  os << what << ": " << out.size() << " of its " << comp.count
     << " components left out, each under " << 100.0 * share
     << " % of the largest one's area (islands; outlets.min_component_area_share): ";
  const size_t named = std::min<size_t>(out.size(), 5);
  for (size_t k = 0; k < named; ++k) {
    const ComponentSize& s = r.islands[k];
    os << (k ? "; " : "") << "at (" << s.centroid.x() << ", " << s.centroid.y() << ", "
       << s.centroid.z() << ") of area " << s.area << " (" << s.triangles << " triangles)";
  }
  if (out.size() > named) os << "; and " << out.size() - named << " smaller";
  r.warnings.push_back(os.str());
}

}  // namespace

OutletStageResult find_and_cap_outlets(TriMesh mesh, const OutletStageParams& p,
                                       const std::string& what) {
  OutletStageResult r;
  Stopwatch clock;
  Topology topo = require_manifold(mesh, what);
  leave_out_islands(mesh, topo, p.find.min_component_area_share, what, r);
  // An open surface (ends clipped in another tool): every hole is an outlet, closed by a
  // fan for the search and cut just inside it afterwards.
  if (!is_closed(topo)) {
    ClosedSurface closed = close_open_ends(mesh, topo, what, p.open_ends);
    r.open_ends = std::move(closed.ends);
    mesh = std::move(closed.mesh);
    topo = require_closed_manifold(mesh, what + " with its holes closed");
    log_info(what + ": " + std::to_string(r.open_ends.size()) + " open ends, each an outlet");
  }
  // Surfaces from other tools may be inward-oriented (normals into the vessel): the
  // outlet step and the caps need outward triangles, so flip such components once here.
  r.flipped_components = orient_outward(mesh, topo);
  if (r.flipped_components > 0)
    r.warnings.push_back(what + ": " + std::to_string(r.flipped_components) +
                         " inward-oriented component(s) reversed to face outward");
  r.seconds_check = clock.seconds();
  clock.restart();
  r.caps_of_input = static_cast<int32_t>(existing_cap_labels(mesh).size());
  OutletParams fp = p.find;
  fp.fail_without_tips = fp.fail_without_tips && r.open_ends.empty() && r.caps_of_input == 0;
  RefineCoarseParams rp;
  rp.max_normal_turn_deg = fp.refine_coarse_deg;
  rp.coarse_crease_share = fp.refine_coarse_crease_share;
  rp.long_edge_ratio = fp.refine_coarse_long_edge_ratio;
  rp.needle_length = fp.refine_needle_length;
  rp.needle_aspect = fp.refine_needle_aspect;
  // A rough, uniformly sampled surface (voxel steps, folded triangles) is searched on a
  // smoothed copy (outlets/search_smoothing.h), refined as the surface would be, and its
  // tips are cut on the surface as given (not refined); when the copy is too coarse
  // (search_smoothing_max_splits) or has no tips, the surface itself is searched.
  r.roughness = measure_roughness(mesh, topo, !r.open_ends.empty());
  fp.min_tip_radius = tip_radius_bound(r.roughness, fp);
  TriMesh smoothed, smoothed_unrefined;  // the latter for cuts that fail (not tips only)
  if (search_needs_smoothing(r.roughness, fp)) {
    smoothed = smoothed_for_search(mesh, topo, fp.search_smoothing_sweeps, !r.open_ends.empty());
    if (!p.tips_only && fp.search_smoothing_rewall_radii > 0) smoothed_unrefined = smoothed;
    Topology smoothed_topo = topo;
    int64_t copy_splits = 0;
    if (fp.refine_coarse_deg > 0) {
      OutletStageResult scratch;
      TriMesh refined = refine_without_crossings(smoothed, topo, rp, what, scratch);
      copy_splits = scratch.refined.split_edges;
      if (scratch.refined.levels > 0) {
        smoothed = std::move(refined);
        smoothed_topo = build_topology(smoothed);
      }
    }
    r.seconds_refine = clock.seconds();
    r.copy_splits_per_triangle = static_cast<double>(copy_splits) / mesh.num_triangles();
    OutletParams fs = fp;
    fs.fail_without_tips = false;
    if (r.copy_splits_per_triangle <= fp.search_smoothing_max_splits)
      r.found = find_outlets(smoothed, smoothed_topo, fs);
    if (!r.found.tips.empty()) {
      r.search_smoothed_sweeps = fp.search_smoothing_sweeps;
      std::ostringstream os;
      os.precision(2);
      os << what << ": rough surface (" << 100.0 * r.roughness.fold_share
         << " % of its edges folded): searched on a copy smoothed by " << fp.search_smoothing_sweeps
         << " sweeps, cut as given";
      log_info(os.str());
    } else {
      smoothed = TriMesh();
      smoothed_unrefined = TriMesh();
    }
    clock.restart();
  }
  // Thin tubes with few triangles around are refined first: the curvature fit needs more
  // than half a tube in its 2-ring. When nothing is then cut (a rerun on our own output),
  // the surface is handed on as it came.
  TriMesh unrefined;
  Topology unrefined_topo;
  if (r.search_smoothed_sweeps == 0) {
    if (fp.refine_coarse_deg > 0) {
      TriMesh refined = refine_without_crossings(mesh, topo, rp, what, r);
      if (r.refined.levels > 0) {
        unrefined = std::move(mesh);
        unrefined_topo = std::move(topo);
        mesh = std::move(refined);
        topo = build_topology(mesh);
        log_info(what + ": refined where too coarse for the curvature fit (" +
                 std::to_string(r.refined.split_edges) + " edges split (" +
                 std::to_string(r.refined.needle_splits) + " of them needles), " +
                 std::to_string(r.refined.added_triangles) + " triangles added)");
      }
    }
    r.seconds_refine += clock.seconds();
    clock.restart();
    r.found = find_outlets(mesh, topo, fp);
  }
  clock.restart();
  for (const std::string& w : r.found.warnings) r.warnings.push_back(what + ": " + w);
  r.plan = plan_cuts(r.search_smoothed_sweeps > 0 ? smoothed : mesh, r.found.tips, r.open_ends);
  smoothed = TriMesh();  // smoothed_unrefined stays for the cuts that fail
  r.seconds_plan = clock.seconds();
  if (r.plan.tips_at_caps > 0)
    log_info(what + ": " + std::to_string(r.plan.tips_at_caps) +
             " tips are caps of the input, kept as they are");
  if (!p.tips_only) {
    if (r.plan.cuts.empty() && r.refined.levels > 0) {
      mesh = std::move(unrefined);
      topo = std::move(unrefined_topo);
    }
    r.capped = truncate_and_cap(mesh, topo, r.plan.cuts, p.inlet, p.capping);
    // Cuts of a smoothed search that fail on the surface as given (where its own triangles
    // fold) are tried once more, all cuts again, with the wall within
    // search_smoothing_rewall_radii of the failed ones taken from the smoothed copy (same
    // vertices); kept when fewer cuts fail.
    if (r.search_smoothed_sweeps > 0 && fp.search_smoothing_rewall_radii > 0 &&
        !r.capped.rejected.empty()) {
      TriMesh local;
      try {
        const int32_t moved_cuts =
            take_wall_from_copy(mesh, topo, smoothed_unrefined, r.capped.rejected,
                                r.plan.tip_of_cut, fp.search_smoothing_rewall_radii, what, &local);
        // The second try as a whole; when it fails, or fails more cuts, the first stands.
        if (moved_cuts > 0) {
          CappedSurface again = truncate_and_cap(local, topo, r.plan.cuts, p.inlet, p.capping);
          if (again.rejected.size() < r.capped.rejected.size()) {
            r.warnings.push_back(
                what + ": the wall around " + std::to_string(moved_cuts) +
                " cut(s) that failed on the surface as given (its triangles fold there) is "
                "taken from the smoothed copy; " +
                std::to_string(r.capped.rejected.size() - again.rejected.size()) +
                " more cut(s) made");
            r.rewalled_cuts = moved_cuts;
            r.capped = std::move(again);
          }
        }
      } catch (const std::exception& e) {
        log_info(what + ": the wall from the smoothed copy was not used: " + e.what());
      }
    }
    for (const std::string& h : r.capped.held_to_input) r.warnings.push_back(what + ": " + h);
    // An open end that cannot be made a planar rim would leave the surface open.
    std::string unmade;
    for (const RejectedCut& c : r.capped.rejected) {
      const int32_t t = r.plan.tip_of_cut[c.cut];
      if (t >= 0) {
        r.warnings.push_back(what + ": " + c.message());
        continue;
      }
      std::ostringstream os;
      const Vec3& x = r.open_ends[-1 - t].center;
      auto tidy = [](double v) { return std::abs(v) < 1e-12 ? 0.0 : v; };  // no "-4.5e-17"
      os << what << ": the open end at (" << tidy(x.x()) << ", " << tidy(x.y()) << ", "
         << tidy(x.z()) << ") cannot be made a planar rim: " << c.reason;
      unmade += (unmade.empty() ? "" : "; ") + os.str();
    }
    if (!unmade.empty()) throw InvalidInput(unmade);
    for (int32_t l : r.capped.mesh.face_labels)
      if (l == kHoleFanLabel) throw StageError(what + ": a hole's fan survived its cut");
  }
  for (const std::string& w : r.warnings) log_warning(w);
  r.searched = std::move(mesh);
  return r;
}

}  // namespace arbor
