// Sensitivity and precision of the outlet finder on the phantom families that look like
// real anatomy (workflows/phantom_families.h: short stubs, flat/flared/bulbous ends, the
// same left open, thin ridged vessels from noisy labels, coarse decimated tubes), per
// family and pooled, as `arbormesh outlets SURFACE --tips-only` sees them.
//   anatomy_bench [--exe ARBORMESH] [--families stubs,flared,...,coarse_extreme] [--seeds 1,2,3]
//                 [--scale S] [--min-radius R] [--smooth METHOD:N[:PASSBAND]] [--label-noise P]
//                 [--islands N] [--fov AXIS:KEEP] [--image-border open[:WALL_DEG]|round]
//                 [--cache DIR]
// The surfaces are written once to DIR (default /tmp/arbormesh-anatomy) and each is run
// through the executable (default: the one built beside this program), so an older build
// can be measured on the same files (--exe). A run that fails finds nothing (its error is
// printed). --scale multiplies every coordinate (models in metres: 0.001, in cm: 0.1).
// --min-radius replaces the family's smallest branch radius (mm; e.g. thin_ridged at 1, 1.5
// or 2 voxels of 0.47 mm), to see how the figures depend on the thinnest vessels.
// --smooth replaces the smoothing of the mask families' surfaces (stubs, thin_ridged, coarse,
// coarse_extreme; METHOD:N[:PASSBAND], e.g. none:0, volume_conserving:20, windowed_sinc:20:0.01
// as 3D Slicer smooths, laplacian:20 for VTK's shrinking Laplacian) and --label-noise
// the share of boundary voxels flipped (thin_ridged's 0.15), to see how the figures depend
// on what a user did with the label; --islands N sets N islands of 1–20 voxels apart from
// the tree in the label of stubs and thin_ridged (a thresholded label's specks; they have
// no ends, so every plane on them is a false one); --fov AXIS:KEEP crops the mask families'
// image to the share KEEP of its grid along AXIS (0, 1, 2), as a scan's field of view ends
// across the tree: the vessels leaving it end flat on the border (kind "border").
// --image-border: the label families' faces on that border left open as the surface stage
// leaves them (open, the default; WALL_DEG replaces the open ends' 30° wall angle that
// bounds the vessels' lean) or smoothed round as a surface from another tool has them.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_options.h"
#include "core/errors.h"
#include "core/log.h"
#include "phantoms/phantom_score.h"
#include "surface/mesh_io.h"
#include "workflows/phantom_families.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

struct Row {
  int truth = 0, found = 0, matched = 0, failed = 0;
  int on_opening = 0;  // of matched: planes in a border end's face only
  double seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string exe = (fs::path(argv[0]).parent_path().parent_path() / "arbormesh").string();
  std::string cache = "/tmp/arbormesh-anatomy";
  std::vector<std::string> families = {"stubs",       "flared", "flared_open",
                                       "thin_ridged", "coarse", "coarse_extreme"};
  std::vector<std::string> seeds = {"1", "2", "3"};
  double scale = 1.0, min_radius = 0, label_noise = -1;
  int islands = 0;
  FamilySmoothing smoothing;
  FamilyView view;
  std::string smooth_name;
  parse_bench_options(
      argc, argv, "anatomy_bench",
      "anatomy_bench [--exe ARBORMESH] [--families stubs,flared,flared_open,"
      "thin_ridged,coarse,coarse_extreme] [--seeds 1,2,3] [--scale S] "
      "[--min-radius R] [--smooth METHOD:N[:PASSBAND]] [--label-noise P] [--islands N] "
      "[--fov AXIS:KEEP] [--image-border open[:WALL_ANGLE_DEG]|round] [--cache DIR]",
      [&](const std::string& a, const std::string& v) {
        if (a == "--exe")
          exe = v;
        else if (a == "--cache")
          cache = v;
        else if (a == "--families")
          families = split_list(v);
        else if (a == "--seeds")
          seeds = split_list(v);
        else if (a == "--scale")
          scale = std::stod(v);
        else if (a == "--min-radius")
          min_radius = std::stod(v);
        else if (a == "--label-noise")
          label_noise = std::stod(v);
        else if (a == "--islands")
          islands = std::stoi(v);
        else if (a == "--fov") {
          const std::vector<std::string> part = split_list(v, ':');
          if (part.size() != 2) return false;
          view.axis = std::stoi(part[0]);
          view.keep = std::stod(part[1]);
        } else if (a == "--image-border") {
          // open[:WALL_ANGLE_DEG] (the surface stage's: the open ends' 30) or round
          const std::vector<std::string> part = split_list(v, ':');
          if (part.empty() || (part[0] != "open" && part[0] != "round") || part.size() > 2)
            return false;
          smoothing.open_image_border = part[0] == "open";
          if (part.size() == 2) smoothing.border_wall_angle_deg = std::stod(part[1]);
          if (v != "open")
            smooth_name += "_" + (part[0] == "round" ? std::string("rb") : "ob" + part[1]);
        } else if (a == "--smooth") {
          const size_t colon = v.find(':');
          try {
            if (colon == std::string::npos) throw InvalidInput("not METHOD:N");
            const std::string method = v.substr(0, colon);
            smoothing.vtk_laplacian = method == "laplacian";
            if (!smoothing.vtk_laplacian) smoothing.method = parse_smoothing_method(method);
            const std::vector<std::string> num = split_list(v.substr(colon + 1), ':');
            if (num.empty() || num.size() > 2) throw InvalidInput("not METHOD:N[:PASSBAND]");
            smoothing.iterations = std::stoi(num[0]);
            if (num.size() == 2) smoothing.passband = std::stod(num[1]);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "anatomy_bench: --smooth %s: %s\n", v.c_str(), e.what());
            return false;
          }
          smooth_name += "_" + v.substr(0, 2) + v.substr(colon + 1);
          std::replace(smooth_name.begin(), smooth_name.end(), ':', 'p');
        } else
          return false;
        return true;
      });
  set_verbosity(Verbosity::quiet);
  fs::create_directories(cache);
  std::map<std::string, Row> rows;
  std::map<std::pair<std::string, std::string>, Row> kinds;  // (family, kind of end)
  Row pooled;
  for (const std::string& fam : families) {
    const PhantomFamily f = parse_phantom_family(fam);
    for (const std::string& sd : seeds) {
      const uint32_t seed = static_cast<uint32_t>(std::stoul(sd));
      PhantomParams p = family_params(f, seed);
      if (min_radius > 0) p.min_radius = min_radius;
      if (label_noise >= 0) p.label_noise = label_noise;
      p.label_islands = islands;
      const PhantomTree tree = make_phantom_tree(p);
      std::vector<PhantomTip> openings;
      std::vector<PhantomTip> truth = tree.tips;
      std::ostringstream name;
      name << fam << "_s" << seed << "_x" << scale;
      if (min_radius > 0) name << "_r" << min_radius;
      if (label_noise >= 0) name << "_n" << label_noise;
      if (islands > 0) name << "_i" << islands;
      if (view.axis >= 0) name << "_f" << view.axis << "_" << view.keep;
      name << smooth_name;
      const fs::path surf =
          fs::path(cache) / (name.str() + (f == PhantomFamily::flared_open ? ".stl" : ".vtp"));
      const fs::path truth_file = fs::path(cache) / (name.str() + ".truth.json");
      if (!fs::exists(surf) || !fs::exists(truth_file)) {
        TriMesh m;
        try {
          m = family_surface(f, tree, p, &openings, smoothing, view);
        } catch (const std::exception& e) {
          std::printf("  %-24s not generated (left out): %s\n", name.str().c_str(), e.what());
          continue;
        }
        for (Vec3& x : m.points) x *= scale;
        // Written under this process's own name and renamed into place, so that benches
        // run side by side on one cache never read each other's half-written files.
        const std::string own = "." + std::to_string(getpid());
        const fs::path surf_tmp = surf.string() + own + surf.extension().string();
        write_surface(m, surf_tmp.string());
        fs::rename(surf_tmp, surf);
        nlohmann::json tj = nlohmann::json::array();
        for (const PhantomTip& t : family_truth(f, tree, openings)) {
          nlohmann::json path = nlohmann::json::array();
          for (const Vec3& q : t.path) path.push_back({q.x(), q.y(), q.z()});
          tj.push_back({{"end", {t.end.x(), t.end.y(), t.end.z()}},
                        {"axis", {t.axis.x(), t.axis.y(), t.axis.z()}},
                        {"base", {t.base.x(), t.base.y(), t.base.z()}},
                        {"radius", t.radius},
                        {"kind", t.kind},
                        {"path", path}});
          if (t.opening_radius > 0) {
            tj.back()["opening"] = {t.opening.x(), t.opening.y(), t.opening.z()};
            tj.back()["opening_normal"] = {t.opening_normal.x(), t.opening_normal.y(),
                                           t.opening_normal.z()};
            tj.back()["opening_radius"] = t.opening_radius;
          }
        }
        const fs::path truth_tmp = truth_file.string() + own;
        std::ofstream(truth_tmp) << tj.dump(1) << "\n";
        fs::rename(truth_tmp, truth_file);
      }
      {
        std::ifstream in(truth_file);
        const nlohmann::json tj = nlohmann::json::parse(in);
        truth.clear();
        for (const auto& t : tj) {
          PhantomTip tip;
          tip.end = Vec3(t["end"][0], t["end"][1], t["end"][2]);
          tip.axis = Vec3(t["axis"][0], t["axis"][1], t["axis"][2]);
          tip.base = Vec3(t["base"][0], t["base"][1], t["base"][2]);
          tip.radius = t["radius"];
          tip.kind = t.value("kind", "round");
          for (const auto& q : t.value("path", nlohmann::json::array()))
            tip.path.emplace_back(q[0], q[1], q[2]);
          if (t.contains("opening")) {
            tip.opening = Vec3(t["opening"][0], t["opening"][1], t["opening"][2]);
            tip.opening_normal =
                Vec3(t["opening_normal"][0], t["opening_normal"][1], t["opening_normal"][2]);
            tip.opening_radius = t["opening_radius"];
          }
          truth.push_back(tip);
        }
      }
      // The report and the error file are this process's own (a second bench on the same
      // cache, say of another build, would otherwise score this one's tips).
      const std::string pid = std::to_string(getpid());
      const fs::path report = fs::path(cache) / (name.str() + ".tips." + pid + ".json");
      fs::remove(report);
      const fs::path err = fs::path(cache) / (name.str() + ".err." + pid);
      const std::string cmd = shell_quote(exe) + " --quiet outlets " + shell_quote(surf.string()) +
                              " --tips-only --report " + shell_quote(report.string()) + " 2> " +
                              shell_quote(err.string());
      Stopwatch clock;
      const int rc = std::system(cmd.c_str());
      const double seconds = clock.seconds();
      std::vector<FoundPlane> found;
      Row& row = rows[fam];
      if (rc == 0 && fs::exists(report)) {
        std::ifstream in(report);
        const nlohmann::json r = nlohmann::json::parse(in);
        for (const auto& o : r["outlets"])
          found.push_back({Vec3(o["center"][0], o["center"][1], o["center"][2]),
                           Vec3(o["normal"][0], o["normal"][1], o["normal"][2])});
      } else {
        std::ifstream in(err);
        std::string line, last;
        while (std::getline(in, line)) last = line;
        std::printf("  %s: exit %d: %s\n", name.str().c_str(), WIFEXITED(rc) ? WEXITSTATUS(rc) : -1,
                    last.c_str());
        ++row.failed;
      }
      // Kept for inspection under the surface's name (the last bench to finish wins).
      std::error_code ignored;
      fs::rename(report, fs::path(cache) / (name.str() + ".tips.json"), ignored);
      fs::rename(err, fs::path(cache) / (name.str() + ".err"), ignored);
      const PhantomScore s = score_against_truth(truth, found, scale);
      row.truth += s.truth, row.found += s.found, row.matched += s.matched, row.seconds += seconds;
      for (size_t t = 0; t < truth.size(); ++t) {
        Row& k = kinds[{fam, truth[t].kind}];
        ++k.truth;
        k.matched += s.found_of_truth[t] >= 0;
        k.on_opening += s.truth_on_opening[t];
      }
      std::printf("  %-24s ends %3d  found %3d  matched %3d  (%.2f s)\n", name.str().c_str(),
                  s.truth, s.found, s.matched, seconds);
    }
  }
  std::printf(
      "\n| family | ends | found | matched | sensitivity | precision | failed runs | seconds |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const std::string& fam : families) {
    const Row& r = rows[fam];
    pooled.truth += r.truth, pooled.found += r.found, pooled.matched += r.matched;
    pooled.failed += r.failed, pooled.seconds += r.seconds;
    std::printf("| %s | %d | %d | %d | %.3f | %.3f | %d | %.1f |\n", fam.c_str(), r.truth, r.found,
                r.matched, r.truth ? double(r.matched) / r.truth : 1.0,
                r.found ? double(r.matched) / r.found : 1.0, r.failed, r.seconds);
  }
  std::printf("| pooled | %d | %d | %d | %.3f | %.3f | %d | %.1f |\n", pooled.truth, pooled.found,
              pooled.matched, pooled.truth ? double(pooled.matched) / pooled.truth : 1.0,
              pooled.found ? double(pooled.matched) / pooled.found : 1.0, pooled.failed,
              pooled.seconds);
  std::printf(
      "\n| family | kind of end | ends | matched | of them in the border's face only | "
      "sensitivity |\n|---|---|---|---|---|---|\n");
  for (const auto& [key, r] : kinds)
    std::printf("| %s | %s | %d | %d | %d | %.3f |\n", key.first.c_str(), key.second.c_str(),
                r.truth, r.matched, r.on_opening, r.truth ? double(r.matched) / r.truth : 1.0);
  std::printf("(executable: %s; scale %g; seeds", exe.c_str(), scale);
  for (const auto& s : seeds) std::printf(" %s", s.c_str());
  std::printf(")\n");
  return 0;
}
