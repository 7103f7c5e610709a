// The skeleton-based alternative for finding tips: CGAL's mean-curvature-flow
// skeletonization (Tagliasacchi et al. 2012) of the same cached phantom surfaces that
// outlets_bench uses, taking the skeleton's degree-1 vertices as tips. Each size runs in a
// child process that is killed at the time cap; sizes run from the smallest up and stop
// after the first one that exceeds the cap. Single-threaded (CGAL's skeletonization is).
//   skeleton_bench [--cache DIR] [--cap-seconds S] [--sizes 100k,250k,...]
//                  [--results outlets_bench.json]
// sens / prec use the 1.5 r criterion below; med_d/r (median over true tips of the distance
// to the nearest skeleton end, in tip radii) and sens3r (share of true tips with an end
// within 3 r, either side) show how far the skeleton's ends fall short of the tips.
// The ratio column divides the skeleton's time by arbormesh's 1-thread tips-only time for
// the same surface, read from the JSON that `outlets_bench --results` wrote.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>
#include <signal.h>
#include <sys/wait.h>

#include <cstdlib>
#include <thread>

#include "bench/bench_common.h"
#include "bench/bench_options.h"

using namespace arbor;
using namespace arbor::bench;

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
using Skeleton = Skeletonization::Skeleton;

/// Runs the skeletonization and writes "seconds peak_bytes n\n x y z\n..." (the degree-1
/// skeleton vertices) to `path`. Called in the child process.
int run_child(const TriMesh& tm, const std::string& path) {
  try {
    Stopwatch clock;
    Mesh mesh;
    std::vector<Mesh::Vertex_index> vi;
    vi.reserve(tm.points.size());
    for (const Vec3& p : tm.points) vi.push_back(mesh.add_vertex(Point(p.x(), p.y(), p.z())));
    for (const Tri& t : tm.triangles)
      if (mesh.add_face(vi[t[0]], vi[t[1]], vi[t[2]]) == Mesh::null_face()) {
        std::fprintf(stderr, "skeleton_bench: CGAL rejected a triangle\n");
        return 3;
      }
    Skeleton skeleton;
    CGAL::extract_mean_curvature_flow_skeleton(mesh, skeleton);
    const double seconds = clock.seconds();
    std::vector<Vec3> ends;
    for (auto v : CGAL::make_range(vertices(skeleton)))
      if (boost::degree(v, skeleton) == 1) {
        const Point& p = skeleton[v].point;
        ends.emplace_back(p.x(), p.y(), p.z());
      }
    std::ofstream f(path);
    f.precision(17);
    f << seconds << " " << peak_rss_bytes() << " " << ends.size() << "\n";
    for (const Vec3& e : ends) f << e.x() << " " << e.y() << " " << e.z() << "\n";
    return f ? 0 : 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skeleton_bench: %s\n", e.what());
    return 5;
  }
}

/// An end point is a found tip when it lies within 1.5 r of the true tip's end, on the
/// inner side of it along the tip axis.
bool end_matches(const TruthTip& t, const Vec3& e) {
  const Vec3 d = e - t.end;
  return d.norm() <= 1.5 * t.radius && d.dot(t.axis) <= 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string cache = "/tmp/arbormesh-bench", sizes, results;
  double cap = 600;
  parse_bench_options(argc, argv, "skeleton_bench",
                      "skeleton_bench [--cache DIR] [--cap-seconds S] [--sizes 100k,250k,...] "
                      "[--results outlets_bench.json]",
                      [&](const std::string& a, const std::string& v) {
                        if (a == "--cache")
                          cache = v;
                        else if (a == "--cap-seconds")
                          cap = std::atof(v.c_str());
                        else if (a == "--sizes")
                          sizes = v;
                        else if (a == "--results")
                          results = v;
                        else
                          return false;
                        return true;
                      });
  set_verbosity(Verbosity::quiet);
  nlohmann::json arbor_rows;
  if (!results.empty() && std::filesystem::exists(results)) {
    std::ifstream in(results);
    arbor_rows = nlohmann::json::parse(in)["rows"];
  }
  std::vector<SurfaceSpec> specs = select_specs(sizes);
  std::sort(specs.begin(), specs.end(), [](const SurfaceSpec& a, const SurfaceSpec& b) {
    return a.root_radius < b.root_radius || (a.root_radius == b.root_radius && !a.raw && b.raw);
  });
  std::printf(
      "skeleton_bench: CGAL extract_mean_curvature_flow_skeleton, 1 thread, cap %.0f s; "
      "arbor_s = outlets_bench find_outlets 1 thread (median)\n",
      cap);
  std::printf("%-9s %9s %5s %6s %5s %5s %10s %8s %9s %10s %7s %7s\n", "size", "triangles", "true",
              "skel", "sens", "prec", "skel_s", "peakMiB", "arbor_s", "skel/arbor", "med_d/r",
              "sens3r");
  bool over = false;
  for (const SurfaceSpec& s : specs) {
    if (over) {
      std::printf("%-9s %9s %5s %6s %5s %5s %10s %8s %9s %10s\n", s.name.c_str(), "-", "-", "-",
                  "-", "-", "not run", "-", "-", "-");
      continue;
    }
    const BenchSurface bs = load_or_make(s, cache);
    const std::string tmp = cache + "/skeleton_" + spec_key(s) + ".txt";
    std::filesystem::remove(tmp);
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("fork");
      return 3;
    }
    if (pid == 0) _exit(run_child(bs.mesh, tmp));
    Stopwatch clock;
    int status = 0;
    bool done = false;
    while (clock.seconds() < cap) {
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        done = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    double arbor_s = NAN;
    for (const auto& row : arbor_rows)
      if (row["size"] == s.name && row.contains("threads_1"))
        arbor_s = row["threads_1"]["tips_only_s"].get<double>();
    char arbor_col[32];
    std::snprintf(arbor_col, sizeof arbor_col, std::isnan(arbor_s) ? "-" : "%.3f", arbor_s);
    if (!done) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      char capcol[32];
      std::snprintf(capcol, sizeof capcol, "> %.0f", cap);
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, std::isnan(arbor_s) ? "-" : "> %.0f", cap / arbor_s);
      std::printf("%-9s %9d %5zu %6s %5s %5s %10s %8s %9s %10s\n", s.name.c_str(),
                  bs.mesh.num_triangles(), bs.truth.size(), "-", "-", "-", capcol, "-", arbor_col,
                  ratio);
      over = true;
      continue;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::printf("%-9s %9d %5zu  skeletonization failed (status %d)\n", s.name.c_str(),
                  bs.mesh.num_triangles(), bs.truth.size(), status);
      continue;
    }
    std::ifstream f(tmp);
    double seconds = 0;
    long long peak = 0;
    size_t n = 0;
    f >> seconds >> peak >> n;
    std::vector<Vec3> ends(n);
    for (Vec3& e : ends) f >> e.x() >> e.y() >> e.z();
    int found = 0, ok = 0;
    for (const TruthTip& t : bs.truth) {
      bool any = false;
      for (const Vec3& e : ends) any = any || end_matches(t, e);
      found += any;
    }
    // Diagnostics: how far the skeleton's ends stop short of the true tips.
    std::vector<double> near;
    int within3 = 0;
    for (const TruthTip& t : bs.truth) {
      double best = INFINITY;
      for (const Vec3& e : ends) best = std::min(best, (e - t.end).norm() / t.radius);
      near.push_back(best);
      within3 += best <= 3.0;
    }
    for (const Vec3& e : ends) {
      bool any = false;
      for (const TruthTip& t : bs.truth) any = any || end_matches(t, e);
      ok += any;
    }
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, std::isnan(arbor_s) ? "-" : "%.0f", seconds / arbor_s);
    std::printf("%-9s %9d %5zu %6zu %5.3f %5.3f %10.2f %8.1f %9s %10s %7.2f %7.3f\n",
                s.name.c_str(), bs.mesh.num_triangles(), bs.truth.size(), n,
                bs.truth.empty() ? 0.0 : double(found) / bs.truth.size(), n ? double(ok) / n : 0.0,
                seconds, peak / 1048576.0, arbor_col, ratio, median(near),
                bs.truth.empty() ? 0.0 : double(within3) / bs.truth.size());
    std::fflush(stdout);
  }
  return 0;
}
