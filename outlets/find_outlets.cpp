#include "outlets/find_outlets.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/orientation.h"
#include "outlets/cut_plane.h"
#include "outlets/flat_end.h"
#include "outlets/grow_tip.h"
#include "outlets/tip_context.h"

namespace arbor {
namespace {

uint64_t spread_bits(uint64_t x) {  // 21 bits → every third bit
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// Stable LSD radix sort by the 64-bit key, 16 bits per pass; passes whose digit is the
// same for every key are skipped. O(n) per pass.
void radix_sort_keys(std::vector<std::pair<uint64_t, int32_t>>& a) {
  std::vector<std::pair<uint64_t, int32_t>> tmp(a.size());
  std::vector<size_t> count(65537);
  for (int shift = 0; shift < 64; shift += 16) {
    std::fill(count.begin(), count.end(), 0);
    for (const auto& e : a) ++count[((e.first >> shift) & 0xffff) + 1];
    if (std::find(count.begin() + 1, count.end(), a.size()) != count.end()) continue;
    for (size_t d = 0; d < 65536; ++d) count[d + 1] += count[d];
    for (const auto& e : a) tmp[count[(e.first >> shift) & 0xffff]++] = e;
    a.swap(tmp);
  }
}

// Quantised key for deterministic ordering of floating-point figures.
int64_t quant(double x, double q) { return static_cast<int64_t>(std::llround(x / q)); }

}  // namespace

namespace {

// reorder_canonical, and when `topo_in` is given the permuted topology (no rebuild).
TriMesh reorder_impl(const TriMesh& mesh, const Topology* topo_in,
                     std::vector<int32_t>* old_of_new_vertex,
                     std::vector<int32_t>* old_of_new_triangle, Topology* topo_out) {
  const int32_t nv = mesh.num_vertices(), nt = mesh.num_triangles();
  BoundingBox box;
  for (const Vec3& p : mesh.points) box.extend(p);
  const Vec3 size = box.size().cwiseMax(1e-300);
  const double scale = 2097151.0 / size.maxCoeff();
  std::vector<std::pair<uint64_t, int32_t>> key(nv);
#pragma omp parallel for schedule(static)
  for (int32_t v = 0; v < nv; ++v) {
    const Vec3 q = (mesh.points[v] - box.min) * scale;
    const uint64_t x = static_cast<uint64_t>(std::clamp(q.x(), 0.0, 2097151.0));
    const uint64_t y = static_cast<uint64_t>(std::clamp(q.y(), 0.0, 2097151.0));
    const uint64_t z = static_cast<uint64_t>(std::clamp(q.z(), 0.0, 2097151.0));
    key[v] = {spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2, v};
  }
  radix_sort_keys(key);  // stable: equal keys stay in index order
  // Equal Morton keys (points closer than 1/2M of the box) are ordered by coordinates,
  // so that the order does not depend on the input's.
  for (size_t i = 0; i < key.size();) {
    size_t j = i + 1;
    while (j < key.size() && key[j].first == key[i].first) ++j;
    if (j - i > 1)
      std::sort(key.begin() + i, key.begin() + j, [&](const auto& a, const auto& b) {
        const Vec3 &pa = mesh.points[a.second], &pb = mesh.points[b.second];
        if (pa.x() != pb.x()) return pa.x() < pb.x();
        if (pa.y() != pb.y()) return pa.y() < pb.y();
        if (pa.z() != pb.z()) return pa.z() < pb.z();
        return a.second < b.second;  // coincident points: no geometric order exists
      });
    i = j;
  }
  std::vector<int32_t> new_of_old(nv);
  TriMesh out;
  out.points.resize(nv);
  std::vector<int32_t> vmap(nv);
#pragma omp parallel for schedule(static)
  for (int32_t i = 0; i < nv; ++i) {
    vmap[i] = key[i].second;
    new_of_old[key[i].second] = i;
    out.points[i] = mesh.points[key[i].second];
  }
  // Triangles: rotate to start at the smallest new index, bucket by it (counting sort),
  // then sort each small bucket by the other two indices.
  std::vector<Tri> rot(nt);
  std::vector<uint8_t> turns(nt, 0);  // new corner k = old corner (k + turns) % 3
  std::vector<int32_t> start(nv + 1, 0);
#pragma omp parallel for schedule(static)
  for (int32_t t = 0; t < nt; ++t) {
    Tri f = {new_of_old[mesh.triangles[t][0]], new_of_old[mesh.triangles[t][1]],
             new_of_old[mesh.triangles[t][2]]};
    while (f[0] > f[1] || f[0] > f[2]) f = {f[1], f[2], f[0]}, ++turns[t];
    rot[t] = f;
  }
  for (int32_t t = 0; t < nt; ++t) ++start[rot[t][0] + 1];
  for (int32_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> order(nt);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t t = 0; t < nt; ++t) order[fill[rot[t][0]]++] = t;
  }
  // Buckets hold about two triangles each: insertion sort, no std::sort call per bucket.
#pragma omp parallel for schedule(static, 4096)
  for (int32_t v = 0; v < nv; ++v)
    for (int32_t i = start[v] + 1; i < start[v + 1]; ++i) {
      const int32_t t = order[i];
      int32_t j = i;
      for (; j > start[v] && rot[t] < rot[order[j - 1]]; --j) order[j] = order[j - 1];
      order[j] = t;
    }
  out.triangles.resize(nt);
#pragma omp parallel for schedule(static)
  for (int32_t i = 0; i < nt; ++i) out.triangles[i] = rot[order[i]];
  if (mesh.has_labels()) {
    out.face_labels.resize(nt);
    for (int32_t i = 0; i < nt; ++i) out.face_labels[i] = mesh.face_labels[order[i]];
  }
  if (topo_in && topo_out) {
    std::vector<int32_t> new_tri(nt);
#pragma omp parallel for schedule(static)
    for (int32_t i = 0; i < nt; ++i) new_tri[order[i]] = i;
    auto map_he = [&](int32_t h) {
      if (h < 0) return h;
      const int32_t t = h / 3;
      return 3 * new_tri[t] + (h % 3 - turns[t] + 3) % 3;
    };
    topo_out->opposite.resize(3 * static_cast<size_t>(nt));
#pragma omp parallel for schedule(static)
    for (int32_t i = 0; i < nt; ++i) {
      const int32_t t = order[i];
      for (int k = 0; k < 3; ++k)
        topo_out->opposite[3 * i + k] = map_he(topo_in->opposite[3 * t + (k + turns[t]) % 3]);
    }
    // The smallest outgoing half-edge of each vertex, so that the fan walks (and all sums
    // over rings) start at the same place for any input order. Closed surfaces only.
    topo_out->vertex_out.assign(nv, -1);
    for (int32_t h = 0; h < 3 * nt; ++h) {
      int32_t& vo = topo_out->vertex_out[out.triangles[h / 3][h % 3]];
      if (vo < 0) vo = h;
    }
  }
  if (old_of_new_vertex) *old_of_new_vertex = std::move(vmap);
  if (old_of_new_triangle) *old_of_new_triangle = std::move(order);
  return out;
}

}  // namespace

TriMesh reorder_canonical(const TriMesh& mesh, std::vector<int32_t>* old_of_new_vertex,
                          std::vector<int32_t>* old_of_new_triangle) {
  return reorder_impl(mesh, nullptr, old_of_new_vertex, old_of_new_triangle, nullptr);
}

OutletResult find_outlets(const TriMesh& mesh, const Topology& topo_in,
                          const OutletParams& params) {
  Stopwatch total;
  StageLog stage("outlets: tip identification");
  validate_mesh(mesh, "find_outlets");
  if (topo_in.opposite.size() != 3 * mesh.triangles.size() ||
      topo_in.vertex_out.size() != mesh.points.size())
    throw InvalidInput("find_outlets: the topology was not built from this mesh");
  if (!is_closed(topo_in))
    require_closed_manifold(mesh, "find_outlets");  // throws, naming a vertex
  if (params.growth_factor <= 1.0 || params.rho_max <= 0 || params.max_iterations < 1 ||
      params.refinements < 0 || params.threads < 0 ||
      !(params.seed_curvature_ratio >= 0 && params.seed_curvature_ratio <= 1) ||
      !(params.seed_deficit_deg >= 0 && params.seed_deficit_deg <= 360) ||
      !(params.steady_orthogonality_deg >= 0 && params.steady_orthogonality_deg < 90) ||
      !(params.axis_depth_radii >= 0) || !(params.axis_above_radii >= 0) ||
      !(params.axis_section_tolerance > 0) || !(params.end_prominence_radii >= 0) ||
      !(params.coarse_start_edges >= 0) || !(params.coarse_start_irc > 0) ||
      params.end_piece_iterations < 0 || !(params.axis_ball_radii >= 0) ||
      !(params.apex_clearance_radii >= 0) || params.axis_passes < 0 ||
      params.search_smoothing_sweeps < 0 ||
      !(params.search_smoothing_fold_share >= 0 && params.search_smoothing_fold_share <= 1) ||
      !(params.search_smoothing_long_edge_share >= 0 &&
        params.search_smoothing_long_edge_share <= 1) ||
      !(params.search_smoothing_rewall_radii >= 0) || !(params.search_smoothing_max_splits >= 0) ||
      !(params.apex_clearance_spread_deg >= 0 && params.apex_clearance_spread_deg <= 180) ||
      !(params.small_flat_rim_deg >= 0 && params.small_flat_rim_deg <= 180) ||
      !(params.small_flat_face_deg >= 0 && params.small_flat_face_deg <= 90) ||
      !(params.oblique_flat_end_deg >= 0 && params.oblique_flat_end_deg < 90) ||
      !(params.border_face_share >= 0 && params.border_face_share <= 1) ||
      !(params.band_skip_share >= 0 && params.band_skip_share <= 1) ||
      !(params.band_skip_share_umbilic >= 0 && params.band_skip_share_umbilic <= 1) ||
      !(params.band_umbilic_ratio >= 0 && params.band_umbilic_ratio <= 1) ||
      !(params.axis_tilt_deg >= 0 && params.axis_tilt_deg <= 90) ||
      !(params.wider_end_ratio >= 0) ||
      !(params.wider_end_roundness >= 0 && params.wider_end_roundness <= 1) ||
      !(params.wider_end_turn_deg >= 0 && params.wider_end_turn_deg <= 180))
    throw InvalidInput(
        "find_outlets: invalid parameters (growth_factor must exceed 1, "
        "rho_max > 0, max_iterations >= 1, refinements >= 0, threads >= 0, "
        "seed_curvature_ratio in [0, 1], seed_deficit_deg in [0, 360], "
        "steady_orthogonality_deg in [0, 90), "
        "axis_depth_radii >= 0, axis_above_radii >= 0, axis_section_tolerance > 0, "
        "end_prominence_radii >= 0, coarse_start_edges >= 0, coarse_start_irc > 0, "
        "end_piece_iterations >= 0, "
        "axis_ball_radii >= 0, apex_clearance_radii >= 0, axis_passes >= 0, "
        "apex_clearance_spread_deg in [0, 180], search_smoothing_sweeps >= 0, "
        "search_smoothing_fold_share and search_smoothing_long_edge_share in [0, 1], "
        "search_smoothing_rewall_radii >= 0, search_smoothing_max_splits >= 0, "
        "small_flat_rim_deg in [0, 180], small_flat_face_deg in [0, 90], "
        "oblique_flat_end_deg in [0, 90), border_face_share in [0, 1], "
        "band_skip_share, band_skip_share_umbilic and band_umbilic_ratio in [0, 1], "
        "axis_tilt_deg in [0, 90], wider_end_ratio >= 0, wider_end_roundness in [0, 1], "
        "wider_end_turn_deg in [0, 180])");

  OutletResult result;
  std::vector<int32_t> vmap, tmap;
  TriMesh reordered;
  Topology topo_re;
  const TriMesh* mp = &mesh;
  const Topology* tp = &topo_in;
  if (params.canonical_order) {
    reordered = reorder_impl(mesh, &topo_in, &vmap, &tmap, &topo_re);
    mp = &reordered;
    tp = &topo_re;
  }
  // Inward-oriented components (some marching-cubes outputs) are flipped on a copy: the
  // curvature signs and the plane normals need outward normals. Triangle ids are kept.
  const Components comp = connected_components(*mp, *tp);
  if (!is_outward(*mp, comp)) {
    if (!params.canonical_order) {
      reordered = mesh;
      topo_re = topo_in;
      mp = &reordered;
      tp = &topo_re;
    }
    const int32_t flipped = orient_outward(reordered, topo_re);
    result.warnings.push_back("find_outlets: " + std::to_string(flipped) +
                              " inward-oriented component(s) flipped");
    log_warning(result.warnings.back());
  }
  const TriMesh& m = *mp;
  const Topology& topo = *tp;
  result.timings.prepare = total.seconds();

  Stopwatch clock;
  const TipContext ctx = make_tip_context(m, topo, comp, params.threads, params.smooth_cut_normals);
  result.timings.curvature = clock.seconds();
  clock.restart();
  const std::vector<int32_t> seeds =
      select_seeds(ctx, params.seed_curvature_ratio, params.seed_deficit_deg);
  result.timings.seeds = clock.seconds();

  Workspace ws(m);
  std::vector<char> grown(m.points.size(), 0), tried(m.points.size(), 0);
  std::vector<int32_t> owner(m.triangles.size(), -1);
  // A tip is at least min_tip_radius_edges segments of its own cut across (a noise bump is
  // an edge or two across, cut by few triangles), and at least min_tip_radius. The cut's
  // segments, not the median edge: a coarse thin vessel in a finely meshed tree counts,
  // and so do long thin triangles along a decimated tube.
  auto too_small = [&](const CutPlaneResult& c) {
    const size_t n = c.cut.rim.triangles.size();
    const double segment = n > 0 ? c.cut.rim.length / static_cast<double>(n) : ctx.edge;
    return c.radius < std::max(params.min_tip_radius, params.min_tip_radius_edges * segment);
  };

  struct Found {
    CutPlaneResult plane;
    int32_t seed;
  };
  std::vector<Found> found;
  auto add_tip = [&](CutPlaneResult&& plane, int32_t seed,
                     const std::vector<int32_t>& extra_grown) {
    for (int32_t t : plane.cut.region)
      if (owner[t] >= 0) return false;  // overlaps a tip found before: merged into it
    const int32_t id = static_cast<int32_t>(found.size());
    for (int32_t t : plane.cut.region) {
      owner[t] = id;
      for (int32_t v : m.triangles[t]) __atomic_store_n(&grown[v], char(1), __ATOMIC_RELAXED);
    }
    for (int32_t v : extra_grown) __atomic_store_n(&grown[v], char(1), __ATOMIC_RELAXED);
    found.push_back({std::move(plane), seed});
    return true;
  };

  std::vector<FlatEnd> border_faces;  // last resorts, added after the growth
  if (params.detect_flat_ends) {
    clock.restart();
    std::vector<FlatEnd> flats = find_flat_ends(ctx, ws, params);
    for (FlatEnd& f : flats) {
      if (too_small(f.plane)) continue;
      if (f.last_resort)
        border_faces.push_back(std::move(f));
      else
        add_tip(std::move(f.plane), f.seed, f.covered_vertices);
    }
    result.timings.flat_ends = clock.seconds();
  }

  int64_t rejected = 0, merged = 0, grow_iters = 0, grow_tris = 0, wasted = 0;
  std::map<std::string, int64_t> reasons;  // statistics only, outside the hot loops
  // Seeds are grown speculatively by all threads, a bounded window ahead, and committed
  // one by one in seed order by the first thread. grow_tip and orient_cut_plane depend
  // only on the context and the seed, and the grown/tried marks only ever get set, so the
  // in-order commit gives exactly the sequential result; a seed marked by an earlier
  // commit is discarded (or, when a thread sees the mark first, not grown at all).
  struct Attempt {
    int32_t seed = -1;
    bool computed = false;
    GrowResult grow;
    CutPlaneResult plane;
    std::exception_ptr error;
  };
  const int nthreads = std::max(1, params.threads > 0 ? params.threads : omp_get_max_threads());
  std::vector<Workspace> spare;  // one more workspace per extra thread
  for (int i = 1; i < nthreads; ++i) spare.emplace_back(m);
  const size_t n_seeds = seeds.size();
  const size_t window = nthreads > 1 ? 64 * static_cast<size_t>(nthreads) : 1;
  std::vector<Attempt> slot(window);
  std::vector<std::atomic<int>> ready(window);  // 1 when slot i % window holds seed i
  for (auto& r : ready) r.store(0, std::memory_order_relaxed);
  std::atomic<size_t> next_claim{0}, committed{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  auto marked = [&](int32_t v) {
    return __atomic_load_n(&grown[v], __ATOMIC_RELAXED) ||
           __atomic_load_n(&tried[v], __ATOMIC_RELAXED);
  };
  auto set_tried = [&](int32_t v) { __atomic_store_n(&tried[v], char(1), __ATOMIC_RELAXED); };
  // Claims the next seed and grows it (unless already marked); false when none is left or
  // the window is full.
  auto work_one = [&](Workspace& w, bool wait_for_window) {
    size_t i = next_claim.load(std::memory_order_relaxed);
    for (;;) {
      if (i >= n_seeds || stop.load(std::memory_order_relaxed)) return false;
      if (i >= committed.load(std::memory_order_acquire) + window) {
        if (!wait_for_window) return false;
        std::this_thread::yield();
        i = next_claim.load(std::memory_order_relaxed);
        continue;
      }
      if (next_claim.compare_exchange_weak(i, i + 1, std::memory_order_relaxed)) break;
    }
    Attempt& at = slot[i % window];
    at.seed = seeds[i];
    at.computed = false;
    at.error = nullptr;
    if (!marked(at.seed)) {
      try {
        at.grow = grow_tip(ctx, w, at.seed, params);
        if (at.grow.accepted) at.plane = orient_cut_plane(ctx, w, at.seed, at.grow, params);
        // Maybe a decimated end's junction: its plane again from the smaller start, unless
        // the growth already came from it (it would be grown and fail the same way).
        if (at.grow.accepted && !at.plane.ok && !at.grow.coarse_start) {
          GrowResult g = grow_tip_from_coarse_start(ctx, w, at.seed, params);
          if (g.accepted) {
            CutPlaneResult c = orient_cut_plane(ctx, w, at.seed, g, params);
            if (c.ok) at.grow = std::move(g), at.plane = std::move(c);
          }
        }
        at.computed = true;
      } catch (...) {
        at.error = std::current_exception();
      }
    }
    ready[i % window].store(1, std::memory_order_release);
    return true;
  };
  auto commit = [&](Attempt& at) {
    const int32_t seed = at.seed;
    if (marked(seed)) {
      wasted += at.computed;
      return;
    }
    GrowResult& g = at.grow;
    if (!g.accepted) {
      ++rejected;
      ++reasons[g.reason];
      grow_iters += g.iterations;
      grow_tris += static_cast<int64_t>(g.patch.triangles.size());
      // A rejected seed's 1-ring would grow the same way: skip it. A tube band (χ = 0)
      // or a junction patch (χ < 0) cannot hold a tip end (it would then be a disc), and
      // its seeds grow similar patches: skip them too, so a tube costs a few bands.
      set_tried(seed);
      for_each_outgoing(m, topo, seed, [&](int32_t h) { set_tried(he_target(m, h)); });
      if (g.chi <= 0) {
        // The core of a band (closer to its centre than its nearest vertex plus
        // band_skip_share of the way out to the sphere radius) is far from any tip end: its
        // seeds would grow the same band. Vertices further out may still reach a tip end, and
        // so may round ones further in (a band that stopped just short of an end).
        double dmin2 = 1e300;
        for (int32_t v : g.patch.vertices)
          dmin2 = std::min(dmin2, (m.points[v] - g.center).squaredNorm());
        const double dmin = std::sqrt(dmin2);
        const double lim = dmin + params.band_skip_share * (g.radius - dmin), lim2 = lim * lim;
        const double lim_u = dmin + params.band_skip_share_umbilic * (g.radius - dmin);
        const double lim_u2 = lim_u * lim_u;
        for (int32_t v : g.patch.vertices) {
          const bool round =
              ctx.curv.k1[v] < 0 && ctx.curv.k2[v] <= params.band_umbilic_ratio * ctx.curv.k1[v];
          if ((m.points[v] - g.center).squaredNorm() <= (round ? lim_u2 : lim2)) set_tried(v);
        }
      }
      return;
    }
    if (!at.plane.ok || too_small(at.plane)) {
      ++rejected;
      ++reasons[at.plane.ok ? std::string("cut smaller than the tip bound")
                            : "cut plane: " + at.plane.reason];
      set_tried(seed);
      for (int32_t v : at.plane.dome) set_tried(v);  // an aneurysm's dome holds no tip
      return;
    }
    if (!add_tip(std::move(at.plane), seed, g.patch.vertices)) {
      ++merged;
      for (int32_t v : g.patch.vertices) set_tried(v);
    }
  };
  clock.restart();
#pragma omp parallel num_threads(nthreads)
  {
    const int tid = omp_get_thread_num();
    Workspace& w = tid == 0 ? ws : spare[tid - 1];
    if (tid != 0) {
      while (work_one(w, true)) {
      }
    } else {
      for (size_t c = 0; c < n_seeds && !stop.load(std::memory_order_relaxed); ++c) {
        // Grow ahead while the seed to commit is not ready; wait only when nothing is left.
        while (!ready[c % window].load(std::memory_order_acquire))
          if (!work_one(w, false)) std::this_thread::yield();
        Attempt& at = slot[c % window];
        if (at.error) {
          failure = at.error;
          stop.store(true);
        } else {
          commit(at);
        }
        at.grow = GrowResult();
        at.plane = CutPlaneResult();
        ready[c % window].store(0, std::memory_order_relaxed);
        committed.store(c + 1, std::memory_order_release);
      }
      stop.store(true);
    }
  }
  result.timings.growth = clock.seconds();
  if (failure) std::rethrow_exception(failure);
  // The image border's faces that no tip reaches: the vessel's end in the border's plane.
  for (FlatEnd& f : border_faces) add_tip(std::move(f.plane), f.seed, f.covered_vertices);

  // Results in input numbering, in a deterministic order.
  const double diag = bounding_box(m).diagonal();
  const double q = 1e-7 * std::max(diag, 1e-300);
  for (Found& f : found) {
    Tip tip;
    tip.center = f.plane.point;
    tip.normal = f.plane.normal.normalized();
    tip.radius = f.plane.radius;
    tip.min_angle_deg = f.plane.min_angle_deg;
    tip.triangles = f.plane.cut.region;
    if (params.canonical_order)
      for (int32_t& t : tip.triangles) t = tmap[t];
    std::sort(tip.triangles.begin(), tip.triangles.end());
    tip.seed_vertex = params.canonical_order ? vmap[f.seed] : f.seed;
    result.tips.push_back(std::move(tip));
  }
  std::sort(result.tips.begin(), result.tips.end(), [&](const Tip& a, const Tip& b) {
    const int64_t ra = quant(a.radius, q), rb = quant(b.radius, q);
    if (ra != rb) return ra > rb;
    for (int k = 0; k < 3; ++k) {
      const int64_t ca = quant(a.center[k], q), cb = quant(b.center[k], q);
      if (ca != cb) return ca < cb;
    }
    return false;
  });
  result.timings.total = total.seconds();
  std::ostringstream os;
  os << result.tips.size() << " tips from " << seeds.size() << " seeds (" << rejected
     << " rejected, " << merged << " merged";
  if (wasted > 0) os << ", " << wasted << " grown in parallel and discarded";
  os << ")";
  stage.finish(os.str());
  for (const auto& [why, count] : reasons)
    log_detail("  rejected seeds: " + std::to_string(count) + " " + why);
  log_detail("  rejected growth: " + std::to_string(grow_iters) + " iterations, last patches " +
             std::to_string(grow_tris) + " triangles");
  if (result.tips.empty() && params.fail_without_tips)
    throw StageError(
        "find_outlets: no tips found (" + std::to_string(seeds.size()) +
        " seeds, none grew into a tip; a surface without tips such as a sphere or torus?)");
  return result;
}

}  // namespace arbor
