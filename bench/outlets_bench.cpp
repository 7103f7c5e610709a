// Times automatic outlet identification (find_outlets) and the whole outlet stage
// (find_outlets + truncate_and_cap) on lung-like phantom surfaces of ~100 k to ~2 M
// triangles (55 to 880 tips), with 1 and 2 threads; counts the tips found against the
// phantom truth. Columns: prep/curv/seeds/flat/growth = OutletTimings; trunc/cap/check =
// truncation, capping and the rest of truncate_and_cap (labels and the closed / manifold /
// outward / self-intersection checks).
// Prints one table (median of --runs runs per cell) and the fitted growth exponent of
// time against triangles; writes the figures as JSON for skeleton_bench.
//   outlets_bench [--cache DIR] [--runs N] [--sizes 100k,250k,...] [--threads 1,2]
//                 [--results FILE.json] [--probe
//                 R,min_radius,spacing[,generations[,length_factor]]]
// Surfaces are generated once and cached in DIR (default /tmp/arbormesh-bench).
#include <omp.h>

#include <cstdlib>
#include <optional>

#include "bench/bench_common.h"
#include "bench/bench_options.h"
#include "outlets/find_outlets.h"
#include "outlets/truncate_and_cap.h"

using namespace arbor;
using namespace arbor::bench;

namespace {

struct Match {
  int truth = 0, found = 0, reported = 0, reported_ok = 0;
};

/// A truth tip is found when a reported plane point lies within 0.6 r of its axis between
/// base and end and the plane normal is within 30° of the tip axis; precision counts the
/// reported planes that match some truth tip.
bool plane_matches(const TruthTip& t, const Tip& tip) {
  const Vec3 a = t.end - t.base;
  const double len = a.norm();
  if (len <= 0) return false;
  const Vec3 u = a / len;
  const Vec3 d = tip.center - t.base;
  const double s = d.dot(u);
  if (s < 0 || s > len) return false;
  if ((d - s * u).norm() > 0.6 * t.radius) return false;
  return tip.normal.normalized().dot(t.axis) >= std::cos(30.0 * M_PI / 180.0);
}

Match match_tips(const std::vector<TruthTip>& truth, const std::vector<Tip>& tips) {
  Match m;
  m.truth = static_cast<int>(truth.size());
  m.reported = static_cast<int>(tips.size());
  std::vector<char> ok(tips.size(), 0);
  for (const TruthTip& t : truth) {
    bool any = false;
    for (size_t k = 0; k < tips.size(); ++k)
      if (plane_matches(t, tips[k])) any = true, ok[k] = 1;
    m.found += any;
  }
  for (char c : ok) m.reported_ok += c;
  return m;
}

struct Cell {  // medians over the runs for one surface and thread count
  double prepare, curvature, seeds, flat_ends, growth, truncation, capping, checks, tips_only,
      outlets;
  double peak_mib, bytes_per_tri, added_bytes_per_tri;
};

int probe(const std::string& arg) {
  std::vector<double> v;
  for (const std::string& item : split_list(arg)) v.push_back(std::stod(item));
  SurfaceSpec s;
  s.name = "probe";
  s.root_radius = v.at(0);
  s.min_radius = v.at(1);
  s.spacing = v.at(2);
  s.generations = v.size() > 3 ? static_cast<int>(v[3]) : 12;
  if (v.size() > 4) s.length_factor = v[4];
  const PhantomParams p = phantom_params(s);
  Stopwatch c;
  const PhantomTree tree = make_phantom_tree(p);
  const ImageGeometry geo = phantom_geometry(tree, s.spacing);
  const double t_tree = c.seconds();
  const MaskImage mask = rasterize_mask(tree, geo);
  const TriMesh mesh = extract_surface(mask);
  std::printf(
      "R=%g m=%g h=%g g=%d: %zu tips, grid %lldx%lldx%lld, %d triangles (tree %.1f s, all %.1f "
      "s)\n",
      s.root_radius, s.min_radius, s.spacing, s.generations, tree.tips.size(),
      static_cast<long long>(geo.size[0]), static_cast<long long>(geo.size[1]),
      static_cast<long long>(geo.size[2]), mesh.num_triangles(), t_tree, c.seconds());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string cache = "/tmp/arbormesh-bench", sizes, results;
  int runs = 5;
  std::vector<int> threads = {1, 2};
  std::string probe_arg;
  parse_bench_options(
      argc, argv, "outlets_bench",
      "outlets_bench [--cache DIR] [--runs N] [--sizes 100k,250k,...] [--threads 1,2] "
      "[--results FILE.json] [--probe R,min_radius,spacing[,generations[,length_factor]]]",
      [&](const std::string& a, const std::string& v) {
        if (a == "--cache")
          cache = v;
        else if (a == "--runs")
          runs = std::max(1, std::atoi(v.c_str()));
        else if (a == "--sizes")
          sizes = v;
        else if (a == "--threads")
          threads = split_ints(v);
        else if (a == "--results")
          results = v;
        else if (a == "--probe")
          probe_arg = v;
        else
          return false;
        return true;
      });
  if (!probe_arg.empty()) return probe(probe_arg);
  set_verbosity(Verbosity::quiet);
  const std::vector<SurfaceSpec> specs = select_specs(sizes);

  std::printf(
      "outlets_bench: median of %d runs; times in seconds; tips-only = find_outlets, "
      "outlets = find_outlets + truncate_and_cap\n",
      runs);
  std::printf(
      "%-9s %9s %3s %5s %5s %5s %5s %6s %6s %6s %6s %6s %6s %6s %6s %7s %7s %9s %7s %6s %6s\n",
      "size", "triangles", "thr", "true", "found", "sens", "prec", "prep", "curv", "seeds", "flat",
      "growth", "trunc", "cap", "check", "tips_s", "outl_s", "tri_per_s", "peakMiB", "B/tri",
      "+B/tri");
  nlohmann::json out = nlohmann::json::array();
  // For the fitted exponent: smoothed surfaces only (the raw one has the same size as one).
  std::vector<std::vector<double>> fit_x(threads.size()), fit_tips(threads.size()),
      fit_outl(threads.size());
  std::vector<std::vector<double>> per_tri(threads.size());
  for (const SurfaceSpec& s : specs) {
    BenchSurface bs = load_or_make(s, cache);
    const Topology topo = build_topology(bs.mesh);
    const int64_t T = bs.mesh.num_triangles();
    nlohmann::json row = {
        {"size", s.name}, {"triangles", T}, {"file", bs.path}, {"truth_tips", bs.truth.size()}};
    for (size_t ti = 0; ti < threads.size(); ++ti) {
      const int nt = threads[ti];
      omp_set_num_threads(nt);
      OutletParams op;
      op.threads = nt;
      std::vector<double> pr, cu, se, fl, gr, tr, ca, ch, tt, to, pk, add;
      Match m;
      for (int r = 0; r < runs; ++r) {
        const int64_t base_rss = current_rss_bytes();
        reset_peak_rss();
        Stopwatch wall;
        const OutletResult res = find_outlets(bs.mesh, topo, op);
        const double t_find = wall.seconds();
        std::vector<CutPlane> cuts;
        cuts.reserve(res.tips.size());
        for (const Tip& t : res.tips) cuts.push_back({t.center, t.normal, t.radius});
        Stopwatch cap_clock;
        const CappedSurface capped = truncate_and_cap(bs.mesh, topo, cuts);
        const double t_cap = cap_clock.seconds();
        const int64_t peak = peak_rss_bytes();
        pr.push_back(res.timings.prepare);
        cu.push_back(res.timings.curvature);
        se.push_back(res.timings.seeds);
        fl.push_back(res.timings.flat_ends);
        gr.push_back(res.timings.growth);
        tr.push_back(capped.seconds_truncation);
        ca.push_back(capped.seconds_capping);
        ch.push_back(t_cap - capped.seconds_truncation - capped.seconds_capping);
        tt.push_back(t_find);
        to.push_back(t_find + t_cap);
        pk.push_back(static_cast<double>(peak));
        add.push_back(static_cast<double>(peak - base_rss));
        if (r == 0) m = match_tips(bs.truth, res.tips);
      }
      const Cell c{median(pr),
                   median(cu),
                   median(se),
                   median(fl),
                   median(gr),
                   median(tr),
                   median(ca),
                   median(ch),
                   median(tt),
                   median(to),
                   median(pk) / 1048576.0,
                   median(pk) / T,
                   median(add) / T};
      const double sens = m.truth ? double(m.found) / m.truth : 0;
      const double prec = m.reported ? double(m.reported_ok) / m.reported : 0;
      std::printf(
          "%-9s %9lld %3d %5d %5d %5.3f %5.3f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f "
          "%7.3f %7.3f %9.0f %7.1f %6.0f %6.0f\n",
          s.name.c_str(), static_cast<long long>(T), nt, m.truth, m.reported, sens, prec, c.prepare,
          c.curvature, c.seeds, c.flat_ends, c.growth, c.truncation, c.capping, c.checks,
          c.tips_only, c.outlets, T / c.outlets, c.peak_mib, c.bytes_per_tri,
          c.added_bytes_per_tri);
      std::fflush(stdout);
      row["threads_" + std::to_string(nt)] = {{"found", m.reported},
                                              {"matched_truth", m.found},
                                              {"sensitivity", sens},
                                              {"precision", prec},
                                              {"prepare_s", c.prepare},
                                              {"curvature_s", c.curvature},
                                              {"seeds_s", c.seeds},
                                              {"flat_ends_s", c.flat_ends},
                                              {"growth_s", c.growth},
                                              {"truncation_s", c.truncation},
                                              {"checks_s", c.checks},
                                              {"capping_s", c.capping},
                                              {"tips_only_s", c.tips_only},
                                              {"outlets_s", c.outlets},
                                              {"peak_mib", c.peak_mib},
                                              {"bytes_per_triangle", c.bytes_per_tri},
                                              {"added_bytes_per_triangle", c.added_bytes_per_tri}};
      if (!s.raw) {
        fit_x[ti].push_back(static_cast<double>(T));
        fit_tips[ti].push_back(c.tips_only);
        fit_outl[ti].push_back(c.outlets);
        per_tri[ti].push_back(c.tips_only / T);
      }
    }
    out.push_back(row);
  }
  std::printf(
      "\nfitted growth exponent (time ~ triangles^k, least squares on log-log, smoothed "
      "surfaces):\n");
  for (size_t ti = 0; ti < threads.size(); ++ti) {
    std::printf("  %d thread(s): tips-only k = %.3f, outlets k = %.3f", threads[ti],
                loglog_slope(fit_x[ti], fit_tips[ti]), loglog_slope(fit_x[ti], fit_outl[ti]));
    if (per_tri[ti].size() >= 2)
      std::printf("; tips-only time per triangle, largest / smallest = %.2f",
                  per_tri[ti].back() / per_tri[ti].front());
    std::printf("\n");
  }
  if (!results.empty()) {
    AtomicOutput o(results);
    std::ofstream f(o.temp_path());
    f << nlohmann::json{{"format", "arbormesh.outlets_bench/1"}, {"runs", runs}, {"rows", out}}
             .dump(1)
      << "\n";
    f.close();
    o.commit();
  }
  return 0;
}
