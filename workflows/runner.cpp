#include "workflows/runner.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "surface/frame.h"
#include "workflows/config.h"
#include "workflows/parameters.h"
#include "workflows/report_html.h"
#include "workflows/stages.h"
#include "workflows/version.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace arbor {
namespace {

constexpr uint64_t kFnvOffset = 1469598103934665603ull, kFnvPrime = 1099511628211ull;

uint64_t fnv(uint64_t h, const char* data, size_t n) {
  for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * kFnvPrime;
  return h;
}

uint64_t fnv_file(uint64_t h, const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read");
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv(h, buf.data(), static_cast<size_t>(in.gcount()));
  }
  return h;
}

std::string hex(uint64_t h) {
  char s[17];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(h));
  return s;
}

json read_previous_report(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return json::object();
  try {
    return json::parse(in);
  } catch (const std::exception&) {
    return json::object();  // an unreadable old report only means nothing is skipped
  }
}

}  // namespace

std::string digest_text(const std::string& text) {
  return hex(fnv(kFnvOffset, text.data(), text.size()));
}

std::string digest_path(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    uint64_t h = kFnvOffset;
    for (const auto& f : files) {
      const std::string name = f.filename().string();
      h = fnv(h, name.data(), name.size());
      h = fnv_file(h, f);
    }
    return hex(h);
  }
  if (!fs::exists(path, ec)) throw IoError(path + ": no such file or folder");
  return hex(fnv_file(kFnvOffset, path));
}

json run_workflow(const json& cfg, const RunOptions& options) {
  const std::string out_dir = cfg["output_dir"];
  ensure_directory(out_dir);
  const fs::path d(out_dir);
  const fs::path report_path = d / "report.json";
  const json previous = read_previous_report(report_path);

  // Every coordinate this run writes is in this frame (surface/frame.h).
  const Frame frame = parse_frame(cfg["surface"]["frame"].get<std::string>());
  const ScopedOutputFrame output_frame(frame);
  json report = {{"format", "arbormesh.report/1"},
                 {"arbormesh_version", version()},
                 {"frame", frame_name(frame)},
                 {"config", cfg},
                 {"stages", json::object()},
                 {"warnings", json::array()},
                 {"status", "running"}};
  Stopwatch total;
  // Each stage hands its result to the next in memory; a skipped stage hands on nothing,
  // so the next reads the file (workflows/stages.h).
  StageHandoff handoff;

  auto save = [&] { write_text_file(report_path.string(), report.dump(2) + "\n"); };

  // Runs one stage unless its digest (inputs + settings + version) matches the previous
  // run's and its outputs still exist.
  auto stage = [&](const std::string& name, const std::string& input, const json& settings,
                   const std::vector<std::string>& outputs, auto&& body) {
    const std::string digest =
        digest_text(version() + "|" + digest_path(input) + "|" + settings.dump());
    bool have_outputs = true;
    for (const auto& o : outputs) have_outputs = have_outputs && fs::exists(o);
    const json& prev = previous.contains("stages") && previous["stages"].contains(name)
                           ? previous["stages"][name]
                           : json(nullptr);
    if (!options.force && have_outputs && prev.is_object() && prev.value("digest", "") == digest &&
        prev.value("status", "") == "done") {
      handoff = StageHandoff{};
      json s = prev;
      s["skipped"] = true;
      report["stages"][name] = s;
      log_info(name + ": unchanged since the last run, skipped (--force re-runs it)");
      return;
    }
    reset_peak_rss();
    json s;
    try {
      s = body();
    } catch (const std::exception& e) {
      report["stages"][name] = {{"status", "failed"}, {"error", e.what()}, {"digest", digest}};
      report["status"] = "failed";
      report["failed_stage"] = name;
      report["seconds_total"] = total.seconds();
      save();
      const std::string msg = "stage " + name + ": " + e.what();
      if (dynamic_cast<const InvalidInput*>(&e)) throw InvalidInput(msg);
      throw StageError(msg);
    }
    s["status"] = "done";
    s["digest"] = digest;
    s["skipped"] = false;
    s["peak_rss_bytes"] = peak_rss_bytes();
    report["stages"][name] = s;
    save();
  };

  // Where the pipeline starts: an image, a mask or a surface.
  const std::string surface_in = cfg["surface"]["input"];
  const std::string mask_in = cfg["segmentation"]["input"];
  std::string mask_path = mask_in;
  std::string surface_path = surface_in;

  // Every stage parameter from the registry (workflows/parameters.h); files set below.
  StageConfigs stages;
  apply_parameters(cfg, stages);

  if (surface_in.empty() && mask_in.empty()) {
    SegmentConfig& seg = stages.segment;
    seg.input = cfg["input"];
    seg.output = (d / "mask.nii.gz").string();
    const json& sj = cfg["segmentation"];
    json settings = sj;
    settings["series_uid"] = cfg["series_uid"];
    stage("segmentation", seg.input, settings, {seg.output},
          [&] { return run_segment(seg, &handoff); });
    mask_path = seg.output;
  }
  if (surface_in.empty()) {
    SurfaceConfig& surf = stages.surface;
    surf.input = mask_path;
    surf.output = (d / "surface.vtp").string();
    const json& sj = cfg["surface"];
    stage("surface", surf.input, sj, {surf.output}, [&] { return run_surface(surf, &handoff); });
    surface_path = surf.output;
  }
  const json& oj = cfg["outlets"];
  if (!oj["enabled"].get<bool>()) {
    report["status"] = "done";
    report["seconds_total"] = total.seconds();
    write_report_html(report, out_dir);
    save();
    return report;
  }
  OutletsConfig& out = stages.outlets;
  out.input = surface_path;
  out.output = out.tips_only ? "" : (d / "capped.vtp").string();
  out.report = (d / "outlets.json").string();
  std::vector<std::string> out_files = {out.report};
  if (!out.tips_only) out_files.push_back(out.output);
  stage("outlets", out.input, oj, out_files, [&] {
    json r = run_outlets(out, &handoff);
    return json{{"outlets", r["summary"]["n_outlets"]},
                {"summary", r["summary"]},
                {"timings_s", r["timings_s"]},
                {"seconds", r["timings_s"]["total"]},
                {"warnings", r["warnings"]}};
  });
  for (const auto& w : report["stages"]["outlets"].value("warnings", json::array()))
    report["warnings"].push_back(w);

  const json& vj = cfg["volume"];
  std::unique_ptr<ReportPicture> picture;
  if (!out.tips_only && vj["enabled"].get<bool>()) {
    // The picture shows the capped surface and its outlets, which the volume stage
    // leaves as they are: it is drawn on the side while the volume is meshed.
    picture = std::make_unique<ReportPicture>(report, out_dir);
    VolumeConfig& vol = stages.volume;
    vol.input = out.output;
    vol.output_dir = out_dir;
    // The inlet's id: from the outlet stage, or from its report when it was skipped.
    if (handoff.inlet_id) {
      vol.inlet_id = *handoff.inlet_id;
    } else {
      std::ifstream rin(out.report);
      const json orep = json::parse(rin);
      for (const auto& o : orep["outlets"])
        if (o["role"] == "inlet") vol.inlet_id = o["id"];
    }
    std::vector<std::string> vol_files = {(d / "mesh-quality.json").string()};
    for (VolumeFormat f : vol.formats) vol_files.push_back((d / volume_output_name(f)).string());
    json settings = vj;
    settings["inlet_id"] = vol.inlet_id;
    stage("volume", vol.input, settings, vol_files, [&] { return run_volume(vol, &handoff); });
  }

  report["status"] = "done";
  report["seconds_total"] = total.seconds();
  report["peak_rss_bytes"] = peak_rss_bytes();
  write_report_html(report, out_dir, {}, picture.get());
  save();
  return report;
}

json run_demo(const std::string& dir) {
  ensure_directory(dir);
  const fs::path d = fs::absolute(dir).lexically_normal();
  PhantomConfig ph;
  ph.params.generations = 3;
  ph.output = (d / "phantom.nii.gz").string();
  ph.truth = (d / "phantom-truth.json").string();
  run_phantom(ph);
  // The phantom's background is 0 and its vessels 400: threshold at the midpoint.
  const std::string yaml =
      "# arbormesh demo: the built-in phantom through every stage (written by `arbormesh demo`)\n"
      "input: phantom.nii.gz\n"
      "output_dir: .\n"
      "segmentation: {lower: 200}\n"
      "surface: {smoothing: {method: volume_conserving, iterations: 20, relaxation: 0.5}}\n"
      "volume: {formats: [vtu, msh, simvascular, openfoam]}\n";
  write_text_file((d / "demo.yaml").string(), yaml);
  RunOptions opt;
  opt.force = true;
  json rep = run_workflow(load_workflow((d / "demo.yaml").string()), opt);
  log_info("demo outputs in " + d.string() +
           ": phantom.nii.gz, phantom-truth.json, demo.yaml, mask.nii.gz, surface.vtp, capped.vtp, "
           "outlets.json, mesh.vtu, mesh.msh, mesh-complete/, openfoam/, mesh-quality.json, "
           "report.json");
  return rep;
}

}  // namespace arbor
