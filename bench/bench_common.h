// Shared by the benchmark programs: the lung-like phantom surfaces (generated once and
// cached as .vtp with their tip truth as .json), medians and least squares. Options and
// lists: bench_options.h.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_options.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "core/topology.h"
#include "core/tri_mesh.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"
#include "surface/mesh_io.h"
#include "surface/smooth.h"

namespace arbor::bench {

/// One benchmark surface: a lung-like phantom tree, its mask at `spacing`, marching
/// cubes, then (unless raw) the default volume-conserving smoothing (20 sweeps).
struct SurfaceSpec {
  std::string name;     ///< row label, e.g. "100k"
  int generations = 8;  ///< PhantomParams::generations
  double root_radius = 3.0;
  double min_radius = 0.6;
  double spacing = 0.2;
  bool raw = false;  ///< the staircase marching-cubes surface (no smoothing)
  uint32_t seed = 2;
  double asymmetry = 0.3;
  double length_factor = 7.0;  ///< PhantomParams::length_factor (segment length / radius)
};

/// The sizes of the table (triangle counts and tips measured: see docs/performance.md).
/// All trees are asymmetric (0.3), Murray's law, segments 5 radii long, smallest tip
/// radius 0.4 mm = 2 voxels of 0.2 mm: about 2,000 triangles per tip (55 tips at 100 k,
/// 880 at 2 M, about 1,200 at 3 M).
inline std::vector<SurfaceSpec> default_specs() {
  auto spec = [](const char* name, double root_radius, bool raw = false) {
    SurfaceSpec s;
    s.name = name;
    s.generations = 12;
    s.root_radius = root_radius;
    s.min_radius = 0.4;
    s.spacing = 0.2;
    s.raw = raw;
    s.length_factor = 5.0;
    return s;
  };
  return {spec("100k", 1.75), spec("250k", 2.4), spec("250k-raw", 2.4, true),
          spec("500k", 3.0),  spec("1M", 3.8),   spec("2M", 4.6),
          spec("3M", 5.3)};
}

struct TruthTip {
  Vec3 end, axis, base;
  double radius = 0;
};

struct BenchSurface {
  SurfaceSpec spec;
  TriMesh mesh;
  std::vector<TruthTip> truth;
  std::string path;  ///< the cached .vtp
};

inline std::string spec_key(const SurfaceSpec& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "lung_g%d_R%.3f_m%.3f_h%.4f_a%.2f_s%u_%s", s.generations,
                s.root_radius, s.min_radius, s.spacing, s.asymmetry, s.seed,
                s.raw ? "raw" : "smooth");
  std::string key = buf;
  if (s.length_factor != 7.0) {  // (older cache names stay valid)
    std::snprintf(buf, sizeof buf, "_L%.2f", s.length_factor);
    key += buf;
  }
  return key;
}

inline Vec3 json_vec(const nlohmann::json& j) {
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

/// Loads the cached surface and truth from `cache_dir`, generating (and caching) them on
/// the first call. Generation time is logged on stderr, not measured.
// The phantom parameters of a benchmark surface.
inline PhantomParams phantom_params(const SurfaceSpec& s) {
  PhantomParams p;
  p.seed = s.seed;
  p.generations = s.generations;
  p.root_radius = s.root_radius;
  p.min_radius = s.min_radius;
  p.asymmetry = s.asymmetry;
  p.spacing = s.spacing;
  p.length_factor = s.length_factor;
  return p;
}

inline BenchSurface load_or_make(const SurfaceSpec& s, const std::string& cache_dir) {
  std::filesystem::create_directories(cache_dir);
  const std::string base = cache_dir + "/" + spec_key(s);
  BenchSurface out;
  out.spec = s;
  out.path = base + ".vtp";
  const std::string truth_path = base + ".json";
  if (std::filesystem::exists(out.path) && std::filesystem::exists(truth_path)) {
    out.mesh = read_surface(out.path);
    std::ifstream in(truth_path);
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& t : j["tips"])
      out.truth.push_back({json_vec(t["end"]), json_vec(t["axis"]), json_vec(t["base"]),
                           t["radius"].get<double>()});
    return out;
  }
  Stopwatch clock;
  const PhantomParams p = phantom_params(s);
  const PhantomTree tree = make_phantom_tree(p);
  const ImageGeometry geo = phantom_geometry(tree, s.spacing);
  {
    const MaskImage mask = rasterize_mask(tree, geo);
    out.mesh = extract_surface(mask);
  }
  if (!s.raw) smooth_surface(out.mesh, SmoothParams{});
  write_surface(out.mesh, out.path);
  nlohmann::json j;
  j["spec"] = spec_key(s);
  j["grid"] = {geo.size[0], geo.size[1], geo.size[2]};
  j["tips"] = nlohmann::json::array();
  for (const PhantomTip& t : tree.tips) {
    out.truth.push_back({t.end, t.axis, t.base, t.radius});
    j["tips"].push_back({{"end", {t.end.x(), t.end.y(), t.end.z()}},
                         {"axis", {t.axis.x(), t.axis.y(), t.axis.z()}},
                         {"base", {t.base.x(), t.base.y(), t.base.z()}},
                         {"radius", t.radius}});
  }
  {
    AtomicOutput o(truth_path);
    std::ofstream f(o.temp_path());
    f << j.dump(1) << "\n";
    f.close();
    o.commit();
  }
  std::fprintf(stderr,
               "bench: generated %s: %d triangles, %zu tips, grid %lldx%lldx%lld in %.1f s\n",
               out.path.c_str(), out.mesh.num_triangles(), out.truth.size(),
               static_cast<long long>(geo.size[0]), static_cast<long long>(geo.size[1]),
               static_cast<long long>(geo.size[2]), clock.seconds());
  // Re-read so the benchmarked mesh is exactly what a cached re-run sees.
  out.mesh = read_surface(out.path);
  return out;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Slope of log(y) against log(x) by least squares (NaN with fewer than 2 points).
inline double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return NAN;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += std::log(x[i]), my += std::log(y[i]);
  mx /= n, my /= n;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxy / sxx;
}

/// Current resident set size in bytes (/proc/self/statm), 0 if unknown.
inline int64_t current_rss_bytes() {
  std::ifstream f("/proc/self/statm");
  long long pages_total = 0, pages_resident = 0;
  if (!(f >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<int64_t>(sysconf(_SC_PAGESIZE));
}

/// Comma-separated names → the default specs whose name is listed (all when empty).
/// The named default surfaces of `list` (comma-separated; empty: all). An item
/// "tree:R:m:h:g:L[:raw]" is a custom tree (root radius, smallest radius, voxel,
/// generations, length factor; e.g. tree:4.45:0.5:0.2:12:7 is the 2 M tree of the
/// first benchmark session).
inline std::vector<SurfaceSpec> select_specs(const std::string& list) {
  std::vector<SurfaceSpec> all = default_specs();
  if (list.empty()) return all;
  std::vector<SurfaceSpec> out;
  for (const std::string& item : split_list(list)) {
    if (item.rfind("tree:", 0) == 0) {
      const std::vector<std::string> f = split_list(item.substr(5), ':');
      if (f.size() < 5)
        throw std::runtime_error("bench: " + item + ": expected tree:R:m:h:g:L[:raw]");
      SurfaceSpec c;
      c.name = "tree";
      c.root_radius = std::stod(f[0]);
      c.min_radius = std::stod(f[1]);
      c.spacing = std::stod(f[2]);
      c.generations = std::stoi(f[3]);
      c.length_factor = std::stod(f[4]);
      c.raw = f.size() > 5 && f[5] == "raw";
      out.push_back(c);
      continue;
    }
    bool known = false;
    for (const SurfaceSpec& s : all)
      if (s.name == item) out.push_back(s), known = true;
    if (!known) throw std::runtime_error("bench: unknown size " + item);
  }
  return out;
}

}  // namespace arbor::bench
