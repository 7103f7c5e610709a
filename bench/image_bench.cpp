// Times the image half of the pipeline (segmentation, marching cubes, smoothing) on
// phantom volumes of a given grid size; prints one row per size with the median of
// several runs and the peak memory.
//   image_bench [--sizes 128,256,512] [--runs 3] [--threads N]   (N: OpenMP threads; default all)
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_options.h"
#include "core/geometry.h"
#include "core/log.h"
#include "phantoms/phantom.h"
#include "segmentation/segment.h"
#include "surface/extract.h"
#include "surface/smooth.h"

using namespace arbor;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {128, 256, 512};
  int runs = 3;
  parse_bench_options(argc, argv, "image_bench",
                      "image_bench [--sizes 128,256,512] [--runs 3] [--threads N]",
                      [&](const std::string& a, const std::string& v) {
                        if (a == "--sizes")
                          sizes = split_ints(v);
                        else if (a == "--runs")
                          runs = std::max(1, std::atoi(v.c_str()));
                        else if (a == "--threads")
                          omp_set_num_threads(std::max(1, std::atoi(v.c_str())));
                        else
                          return false;
                        return true;
                      });
  std::printf("OpenMP threads: %d\n", omp_get_max_threads());
  set_verbosity(Verbosity::quiet);
  std::printf("%-6s %12s %8s %10s %10s %10s %10s %12s %10s\n", "grid", "voxels", "tips",
              "segment_s", "mcubes_s", "smooth_s", "triangles", "tri_per_s", "peak_MiB");
  for (const int n : sizes) {
    // A tree whose bounding box fills an n³ grid: spacing chosen from the tree's extent.
    PhantomParams p;
    p.generations = 5;
    p.seed = 11;
    PhantomTree tree = make_phantom_tree(p);
    const Vec3 ext = tree.bounds().size();
    const double spacing = ext.maxCoeff() / (n - 8);
    p.spacing = spacing;
    const ImageGeometry geo = phantom_geometry(tree, spacing);
    const GrayImage image = rasterize_gray(tree, geo, p);
    std::vector<double> ts, tm, tsm;
    int64_t tris = 0;
    for (int r = 0; r < runs; ++r) {
      Stopwatch c;
      SegmentParams sp;
      sp.lower = 0.5 * (p.foreground + p.background);
      const SegmentResult seg = segment(image, sp);
      ts.push_back(c.seconds());
      c.restart();
      TriMesh mesh = extract_surface(seg.mask);
      tm.push_back(c.seconds());
      c.restart();
      smooth_surface(mesh, SmoothParams{});
      tsm.push_back(c.seconds());
      tris = mesh.num_triangles();
    }
    const double total = median(tm) + median(tsm);
    std::printf("%-6d %12lld %8zu %10.3f %10.3f %10.3f %10lld %12.0f %10.1f\n", n,
                static_cast<long long>(geo.num_voxels()), tree.tips.size(), median(ts), median(tm),
                median(tsm), static_cast<long long>(tris), tris / total,
                peak_rss_bytes() / 1048576.0);
    std::fflush(stdout);
  }
  return 0;
}
