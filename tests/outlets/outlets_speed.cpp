// Speed and memory figures of the outlet identification (not a test): curvature time per
// million vertices with 1 and 2 threads, find_outlets on a ~1.8 M-triangle capsule and on
// phantom-tree surfaces, peak resident memory per triangle.
//   outlets_speed [n_around (500)] [tree generations (8)]
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "core/log.h"
#include "core/shapes.h"
#include "outlets/curvature.h"
#include "outlets/find_outlets.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/smooth.h"

using namespace arbor;

static void time_surface(const char* what, const TriMesh& m) {
  const Topology topo = build_topology(m);
  for (int threads : {1, 2}) {
    const std::clock_t c0 = std::clock();
    Stopwatch w;
    const Curvatures c = compute_curvatures(m, topo, threads);
    const double wall = w.seconds(), cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf(
        "%s: compute_curvatures, %d thread(s): %.3f s wall, %.3f s CPU = %.3f s wall per M "
        "vertices\n",
        what, threads, wall, cpu, wall / (m.num_vertices() / 1e6));
  }
  for (int threads : {1, 2}) {
    OutletParams p;
    p.threads = threads;
    reset_peak_rss();
    const int64_t before = peak_rss_bytes();
    const std::clock_t c0 = std::clock();
    Stopwatch w;
    const OutletResult r = find_outlets(m, topo, p);
    const double wall = w.seconds(), cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const int64_t peak = peak_rss_bytes();
    std::printf(
        "%s: find_outlets, %d thread(s): %d triangles, %zu tips, %.3f s wall, %.3f s CPU "
        "(curvature %.3f, seeds %.3f, growth %.3f, flat ends %.3f); peak RSS growth %.1f MB = %.0f "
        "B/triangle\n",
        what, threads, m.num_triangles(), r.tips.size(), wall, cpu, r.timings.curvature,
        r.timings.seeds, r.timings.growth, r.timings.flat_ends, (peak - before) / 1e6,
        double(peak - before) / m.num_triangles());
  }
}

int main(int argc, char** argv) {
  set_verbosity(Verbosity::quiet);
  const int n = argc > 1 ? std::atoi(argv[1]) : 500;
  const int gen = argc > 2 ? std::atoi(argv[2]) : 8;
  time_surface("capsule", make_capsule(1.0, 20.0, n));
  PhantomParams p;
  p.generations = gen;
  const PhantomTree tree = make_phantom_tree(p);
  const ImageGeometry g = phantom_geometry(tree, 0.1);
  TriMesh raw = extract_surface(rasterize_mask(tree, g));
  time_surface("tree raw", raw);
  smooth_surface(raw, SmoothParams{});
  time_surface("tree smoothed", raw);
  return 0;
}
