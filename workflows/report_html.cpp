#include "workflows/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "surface/headless_render.h"
#include "surface/mesh_io.h"
#include "surface/render.h"
#include "surface/vtk_convert.h"
#include "workflows/dihedral_histogram.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace arbor {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::string num(const json& v, int digits = 3) {
  if (!v.is_number()) return "&ndash;";
  char s[64];
  std::snprintf(s, sizeof s, "%.*f", digits, v.get<double>());
  return s;
}

std::string sci(const json& v) {
  if (!v.is_number()) return "&ndash;";
  char s[64];
  std::snprintf(s, sizeof s, "%.2e", v.get<double>());
  return s;
}

std::string count(const json& v) {
  if (!v.is_number()) return "&ndash;";
  // Thousands separated by thin spaces, so big counts read at a glance.
  std::string d = std::to_string(v.get<int64_t>()), out;
  const size_t start = d[0] == '-' ? 1 : 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (i > start && (d.size() - i) % 3 == 0) out += "&#8201;";
    out += d[i];
  }
  return out;
}

std::string text_of(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

bool newer_than(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  const auto ta = fs::last_write_time(a, ec1), tb = fs::last_write_time(b, ec2);
  return !ec1 && !ec2 && ta >= tb;
}

// The surface to draw: the capped, labelled one when the run made it.
fs::path surface_to_draw(const json& report, const fs::path& d) {
  if (fs::exists(d / "capped.vtp")) return d / "capped.vtp";
  if (fs::exists(d / "surface.vtp")) return d / "surface.vtp";
  const json& in = report["config"]["surface"]["input"];
  if (in.is_string() && !in.get<std::string>().empty()) return in.get<std::string>();
  return {};
}

}  // namespace

struct ReportPicture::State {
  std::string name;  // the picture's file name once it is there (or kept from before)
  std::string why;   // why there is none, when that is already known
  std::unique_ptr<BackgroundRender> drawing;
  bool quiet = false;  // no picture wanted: no warning either
};

ReportPicture::ReportPicture(const json& report, const std::string& output_dir,
                             const ReportHtmlParams& params)
    : s_(std::make_unique<State>()) {
  const fs::path d(output_dir);
  const fs::path png = d / report_picture_name();
  if (!params.picture) {
    s_->quiet = true;
    return;
  }
  const fs::path surf = surface_to_draw(report, d);
  if (surf.empty()) {
    s_->why = "no picture: the run made no surface";
    return;
  }
  if (fs::exists(png) && newer_than(png, surf) &&
      (!fs::exists(d / "outlets.json") || newer_than(png, d / "outlets.json"))) {
    s_->name = report_picture_name();
    return;
  }
  try {
    const json outlets = read_json(d / "outlets.json");
    const TriMesh mesh = read_surface(surf.string());
    vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
    RenderParams rp;
    rp.width = params.picture_width;
    rp.height = params.picture_height;
    rp.views = principal_views(*poly);
    rp.zoom = 1.0;
    rp.max_cells_with_edges = 4000;  // denser edges turn the picture grey and hide the colours
    if (outlets.is_object())
      for (const auto& o : outlets.value("outlets", json::array())) {
        const Eigen::Vector3d c(o["center"][0], o["center"][1], o["center"][2]);
        const Eigen::Vector3d n(o["normal"][0], o["normal"][1], o["normal"][2]);
        const double r = o.value("radius", 0.0);
        RenderLabel l;
        l.position = c + n * (1.5 * r + 0.5);  // just beyond the cap, where the tip was
        l.text = " " + std::to_string(o["id"].get<int>()) + " ";
        l.colour_id = o["id"].get<int>();
        rp.labels.push_back(l);
      }
    HeadlessParams hp;
    hp.timeout_s = params.render_timeout_s;
    s_->drawing = std::make_unique<BackgroundRender>(*poly, png.string(), rp, hp);
  } catch (const std::exception& e) {
    s_->why = std::string("no picture of the surface: ") + e.what();
  }
  if (!s_->drawing) {
    std::error_code ec;
    fs::remove(png, ec);  // a picture of an older result would mislead
  }
}

ReportPicture::~ReportPicture() = default;

std::string ReportPicture::finish(json& warnings) {
  if (s_->drawing) {
    const std::string why = s_->drawing->finish();
    s_->drawing.reset();
    if (why.empty())
      s_->name = report_picture_name();
    else
      s_->why = "no picture of the surface: " + why;
  }
  if (s_->name.empty() && !s_->quiet && !s_->why.empty()) {
    warnings.push_back("report.html: " + s_->why);
    log_warning("report.html: " + s_->why);
    s_->quiet = true;  // said once
  }
  return s_->name;
}

namespace {

std::string svg_histogram(const DihedralHistogram& h) {
  const int w = 760, ht = 280, left = 60, right = 20, top = 20, bottom = 40;
  const double pw = w - left - right, ph = ht - top - bottom;
  int64_t peak = 1;
  for (size_t i = 0; i < h.min_counts.size(); ++i)
    peak = std::max({peak, h.min_counts[i], h.max_counts[i]});
  const size_t bins = h.min_counts.size();
  const double bw = pw / static_cast<double>(bins);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << ht
    << "\" role=\"img\" "
    << "aria-label=\"histogram of dihedral angles\">\n";
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"#fafafa\" stroke=\"#999\"/>\n";
  char buf[256];
  for (size_t i = 0; i < bins; ++i) {
    const double x = left + bw * static_cast<double>(i);
    const double hmin = ph * static_cast<double>(h.min_counts[i]) / static_cast<double>(peak);
    const double hmax = ph * static_cast<double>(h.max_counts[i]) / static_cast<double>(peak);
    const double lo = h.bin_deg * static_cast<double>(i), hi = lo + h.bin_deg;
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                  "fill=\"#3b6fb6\"><title>smallest angle "
                  "%g-%g&#176;: %lld tets</title></rect>\n",
                  x + 0.5, top + ph - hmin, bw / 2 - 0.5, hmin, lo, hi,
                  static_cast<long long>(h.min_counts[i]));
    s << buf;
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                  "fill=\"#e08a2c\"><title>largest angle "
                  "%g-%g&#176;: %lld tets</title></rect>\n",
                  x + bw / 2, top + ph - hmax, bw / 2 - 0.5, hmax, lo, hi,
                  static_cast<long long>(h.max_counts[i]));
    s << buf;
  }
  for (int deg = 0; deg <= 180; deg += 30) {
    const double x = left + pw * deg / 180.0;
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#999\"/><text "
                  "x=\"%.1f\" y=\"%.1f\" "
                  "font-size=\"12\" text-anchor=\"middle\">%d&#176;</text>\n",
                  x, top + ph, x, top + ph + 5, x, top + ph + 18, deg);
    s << buf;
  }
  std::snprintf(buf, sizeof buf,
                "<text x=\"%d\" y=\"%d\" font-size=\"12\" text-anchor=\"end\">%lld</text><text "
                "x=\"%d\" y=\"%.1f\" "
                "font-size=\"12\" text-anchor=\"end\">0</text>\n",
                left - 6, top + 10, static_cast<long long>(peak), left - 6, top + ph);
  s << buf;
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << ht - 4
    << "\" font-size=\"12\" text-anchor=\"middle\">dihedral angle (bins of " << h.bin_deg
    << "&#176;); bar height: number of tetrahedra</text>\n";
  s << "</svg>\n";
  return s.str();
}

void facts_section(std::ostringstream& h, const json& report) {
  const json& cfg = report["config"];
  h << "<table class=\"facts\">\n";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>\n";
  };
  row("status", "<span class=\"" + html_escape(report.value("status", "?")) + "\">" +
                    html_escape(report.value("status", "?")) + "</span>");
  if (cfg.is_object()) {
    row("input", html_escape(text_of(cfg["input"])));
    row("output folder", html_escape(text_of(cfg["output_dir"])));
  }
  row("arbormesh", html_escape(report.value("arbormesh_version", "?")));
  row("total time", num(report.value("seconds_total", json(nullptr)), 2) + " s");
  if (report.contains("peak_rss_bytes"))
    row("peak memory", num(report["peak_rss_bytes"].get<double>() / 1048576.0, 0) + " MiB");
  if (report.contains("frame")) row("frame", html_escape(text_of(report["frame"])));
  h << "</table>\n";
}

void outlets_section(std::ostringstream& h, const json& outlets) {
  h << "<h2>Outlets</h2>\n";
  if (!outlets.is_object()) {
    h << "<p class=\"note\">No outlets.json in this folder (the outlets stage did not run).</p>\n";
    return;
  }
  const json list = outlets.value("outlets", json::array());
  h << "<p>" << list.size() << " outlets; wall id " << text_of(outlets.value("wall_id", json(1)))
    << ". Radius = &radic;(area/&pi;); the normal points out of the domain.</p>\n";
  h << "<table class=\"outlets\">\n<tr><th></th><th>id</th><th>role</th><th>radius "
       "(mm)</th><th>area (mm&sup2;)</th>"
       "<th>normal</th><th>centre (mm)</th></tr>\n";
  for (const auto& o : list) {
    const int id = o.value("id", 0);
    auto vec = [](const json& v, int digits) {
      if (!v.is_array() || v.size() != 3) return std::string("&ndash;");
      return "(" + num(v[0], digits) + ", " + num(v[1], digits) + ", " + num(v[2], digits) + ")";
    };
    h << "<tr id=\"outlet-" << id
      << "\"><td><span class=\"swatch\" style=\"background:" << label_colour_hex(id)
      << "\"></span></td><td class=\"outlet-id\">" << id << "</td><td>"
      << html_escape(o.value("role", "")) << "</td><td>" << num(o.value("radius", json(nullptr)))
      << "</td><td>" << num(o.value("area", json(nullptr))) << "</td><td>"
      << vec(o.value("normal", json(nullptr)), 3) << "</td><td>"
      << vec(o.value("center", json(nullptr)), 2) << "</td></tr>\n";
  }
  h << "</table>\n";
  const json& summary = outlets.value("summary", json::object());
  const json rejected = summary.value("rejected", json::array());
  if (!rejected.empty()) {
    h << "<p>Left uncut (" << rejected.size() << "):</p>\n<ul>\n";
    for (const auto& r : rejected)
      h << "<li>centre " << html_escape(r.value("center", json::array()).dump()) << ", radius "
        << num(r.value("radius", json(nullptr))) << " mm: " << html_escape(r.value("reason", ""))
        << "</li>\n";
    h << "</ul>\n";
  }
}

void stages_section(std::ostringstream& h, const json& report) {
  h << "<h2>Stage times</h2>\n<table "
       "class=\"stages\">\n<tr><th>stage</th><th>status</th><th>seconds</th>"
       "<th>peak memory (MiB)</th><th>result</th></tr>\n";
  const json& stages = report.value("stages", json::object());
  std::vector<std::string> order = {"segmentation", "surface", "outlets", "volume"};
  for (auto it = stages.begin(); it != stages.end(); ++it)
    if (std::find(order.begin(), order.end(), it.key()) == order.end()) order.push_back(it.key());
  for (const auto& name : order) {
    if (!stages.contains(name)) continue;
    const json& s = stages[name];
    std::string result;
    if (s.contains("error"))
      result = "<span class=\"failed\">" + html_escape(text_of(s["error"])) + "</span>";
    else if (s.contains("voxels"))
      result = count(s["voxels"]) + " voxels inside";
    else if (s.contains("triangles"))
      result = count(s["triangles"]) + " triangles";
    else if (s.contains("outlets"))
      result = count(s["outlets"]) + " outlets";
    else if (s.contains("tets"))
      result = count(s["tets"]) + " tetrahedra";
    std::string status = html_escape(s.value("status", "?"));
    if (s.value("skipped", false)) status += " (unchanged, skipped)";
    const json rss = s.contains("peak_rss_bytes")
                         ? json(s["peak_rss_bytes"].get<double>() / 1048576.0)
                         : json(nullptr);
    h << "<tr><td>" << html_escape(name) << "</td><td>" << status << "</td><td>"
      << num(s.value("seconds", json(nullptr)), 2) << "</td><td>" << num(rss, 0) << "</td><td>"
      << result << "</td></tr>\n";
  }
  h << "</table>\n";
  if (stages.contains("outlets") && stages["outlets"].contains("timings_s")) {
    h << "<p class=\"note\">Outlet steps (s):";
    for (const auto& [k, v] : stages["outlets"]["timings_s"].items())
      h << " " << html_escape(k) << " " << num(v, 3) << ";";
    h << "</p>\n";
  }
}

void quality_section(std::ostringstream& h, const fs::path& d, const json& quality,
                     const ReportHtmlParams& params) {
  h << "<h2>Mesh quality</h2>\n";
  if (!quality.is_object()) {
    h << "<p class=\"note\">No mesh-quality.json in this folder (the volume stage did not "
         "run).</p>\n";
    return;
  }
  h << "<table class=\"facts\">\n";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>\n";
  };
  row("tetrahedra", count(quality.value("tets", json(nullptr))));
  row("points", count(quality.value("points", json(nullptr))));
  row("dihedral angles", "smallest " + num(quality.value("min_dihedral_deg", json(nullptr)), 2) +
                             "&#176;, median of the smallest per tet " +
                             num(quality.value("median_dihedral_deg", json(nullptr)), 2) +
                             "&#176;, largest " +
                             num(quality.value("max_dihedral_deg", json(nullptr)), 2) + "&#176;");
  const json re = quality.value("radius_edge", json::object());
  std::string res;
  for (const char* k : {"p50", "p90", "p99", "p99.9", "max"})
    res += std::string(k) + " " + num(re.value(k, json(nullptr))) + "; ";
  row("radius / shortest edge", res + "(regular tetrahedron 0.612)");
  row("volume", num(quality.value("volume", json(nullptr))) + " mm&sup3; (surface encloses " +
                    num(quality.value("surface_volume", json(nullptr))) +
                    " mm&sup3;; relative difference " +
                    sci(quality.value("volume_relative_difference", json(nullptr))) + ")");
  std::string faces;
  for (const auto& f : quality.value("surfaces", json::array()))
    faces += "id " + text_of(f.value("id", json(0))) + ": " + count(f.value("faces", json(0))) +
             " faces, " + num(f.value("area", json(nullptr)), 2) + " mm&sup2;<br>";
  row("boundary faces", faces);
  h << "</table>\n";

  fs::path vtu = d / "mesh.vtu";
  if (!fs::exists(vtu)) vtu = d / "mesh-complete" / "mesh-complete.mesh.vtu";
  if (!fs::exists(vtu)) {
    h << "<p class=\"note\">No histogram: neither mesh.vtu nor mesh-complete/ was written "
         "(volume.formats).</p>\n";
    return;
  }
  try {
    const DihedralHistogram hist = dihedral_histogram_vtu(vtu.string(), params.histogram_bin_deg);
    h << "<h3>Dihedral angles of the " << count(json(hist.tets)) << " tetrahedra</h3>\n"
      << "<p><span class=\"swatch\" style=\"background:#3b6fb6\"></span> smallest angle of each "
         "tet &nbsp; "
      << "<span class=\"swatch\" style=\"background:#e08a2c\"></span> largest angle of each tet "
         "(read from "
      << html_escape(fs::relative(vtu, d).string()) << ")</p>\n"
      << svg_histogram(hist);
    // The tails matter most to a solver and are too thin to see as bars.
    int64_t below10 = 0, above160 = 0;
    for (size_t i = 0; i < hist.min_counts.size(); ++i) {
      if ((i + 1) * hist.bin_deg <= 10.0) below10 += hist.min_counts[i];
      if (i * hist.bin_deg >= 160.0) above160 += hist.max_counts[i];
    }
    h << "<p>Tetrahedra with an angle below 10&#176;: " << count(json(below10))
      << "; above 160&#176;: " << count(json(above160)) << ".</p>\n";
  } catch (const std::exception& e) {
    h << "<p class=\"note\">No histogram: " << html_escape(e.what()) << "</p>\n";
  }
}

const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;max-width:1700px;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0}th,td{border:1px solid #ccc;padding:3px "
    "8px;text-align:left}"
    "th{background:#f0f0f0}td{font-variant-numeric:tabular-nums}"
    ".swatch{display:inline-block;width:1.1em;height:1.1em;border:1px solid "
    "#444;vertical-align:middle}"
    ".note{color:#666}.failed{color:#b00;font-weight:bold}.done{color:#070;font-weight:bold}"
    "img.surface{max-width:100%;border:1px solid #ccc}";

}  // namespace

void write_report_html(json& report, const std::string& output_dir, const ReportHtmlParams& params,
                       ReportPicture* started) {
  Stopwatch clock;
  const fs::path d(output_dir);
  const json outlets = read_json(d / "outlets.json");
  const json quality = read_json(d / "mesh-quality.json");
  if (!report.contains("warnings") || !report["warnings"].is_array())
    report["warnings"] = json::array();
  std::unique_ptr<ReportPicture> own;
  if (started == nullptr) {
    own = std::make_unique<ReportPicture>(report, output_dir, params);
    started = own.get();
  }
  const std::string picture = started->finish(report["warnings"]);

  std::ostringstream h;
  const json& cfg = report["config"];
  const std::string name = cfg.is_object() && cfg["input"].is_string()
                               ? fs::path(cfg["input"].get<std::string>()).filename().string()
                               : "";
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>arbormesh "
       "report"
    << (name.empty() ? "" : ": " + html_escape(name)) << "</title>\n<style>" << kStyle
    << "</style>\n</head>\n<body>\n";
  h << "<h1>arbormesh report" << (name.empty() ? "" : ": " + html_escape(name)) << "</h1>\n";
  facts_section(h, report);

  h << "<h2>Labelled surface</h2>\n";
  if (!picture.empty())
    h << "<p><img class=\"surface\" src=\"" << html_escape(picture)
      << "\" alt=\"the labelled surface from two directions\"></p>\n<p class=\"note\">Wall grey, "
         "each outlet in its "
         "colour and numbered with its id (the numbers sit just beyond the caps); left: looking "
         "along the shortest "
         "principal axis of the surface, right: along the middle one, both tilted by 25&#176; "
         "along the longest.</p>\n";
  else
    h << "<p class=\"note\">No picture (see the warnings).</p>\n";

  outlets_section(h, outlets);
  stages_section(h, report);
  quality_section(h, d, quality, params);

  h << "<h2>Warnings</h2>\n";
  const json& warnings = report["warnings"];
  if (warnings.empty())
    h << "<p>None.</p>\n";
  else {
    h << "<ul class=\"warnings\">\n";
    for (const auto& w : warnings) h << "<li>" << html_escape(text_of(w)) << "</li>\n";
    h << "</ul>\n";
  }
  if (report.contains("failed_stage"))
    h << "<p class=\"failed\">Failed at stage " << html_escape(text_of(report["failed_stage"]))
      << ".</p>\n";
  h << "<p class=\"note\">Written by arbormesh "
    << html_escape(report.value("arbormesh_version", "")) << " beside "
    << "report.json (the same figures, machine-readable).</p>\n</body>\n</html>\n";

  write_text_file((d / "report.html").string(), h.str());
  report["report_html"] = {{"path", (d / "report.html").string()},
                           {"picture", picture.empty() ? json(nullptr) : json(picture)},
                           {"seconds", clock.seconds()}};
}

}  // namespace arbor
