// report.html: the page a person looks at before simulating a result. Written beside
// report.json at the end of `arbormesh run`: a picture of the labelled surface (two views,
// outlets coloured and numbered), the outlet table, stage times, mesh quality with a
// histogram of dihedral angles, and the warnings. Plain HTML; the picture is a PNG beside
// it (relative path); nothing is fetched from the network.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace arbor {

struct ReportHtmlParams {
  bool picture = true;       ///< render report-surface.png (false: a page without picture)
  int picture_width = 1600;  ///< pixels (two views side by side)
  int picture_height = 800;  ///< pixels
  double render_timeout_s =
      120;  ///< the renderer is stopped after this long (no picture, a warning)
  double histogram_bin_deg = 5;  ///< width of a dihedral-angle bin
};

/// The name of the picture beside report.html.
inline const char* report_picture_name() { return "report-surface.png"; }

/// report-surface.png drawn while later stages run: the constructor decides from the
/// files in output_dir (as write_report_html does) and starts the drawing in the
/// background; finish() waits for it and returns the picture's name, or "" after
/// appending the reason to `warnings`. Start it only once nothing it shows will change
/// (after the outlets stage: the volume stage leaves capped.vtp and outlets.json as they
/// are).
class ReportPicture {
 public:
  ReportPicture(const nlohmann::json& report, const std::string& output_dir,
                const ReportHtmlParams& params = {});
  ~ReportPicture();
  std::string finish(nlohmann::json& warnings);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Writes `output_dir`/report.html (and report-surface.png) from the run report and the
/// files the run left in output_dir (capped.vtp or surface.vtp, outlets.json,
/// mesh-quality.json, mesh.vtu or mesh-complete/mesh-complete.mesh.vtu). Whatever cannot
/// be shown is left out with a note on the page, and a warning is appended to
/// report["warnings"] when the picture could not be made; report["report_html"] gets
/// {"path", "picture" (file name or null), "seconds"}. The picture is kept from an earlier
/// run when it is newer than the surface and outlets.json. Throws IoError only when
/// report.html itself cannot be written. `started`: the picture begun earlier, if any.
void write_report_html(nlohmann::json& report, const std::string& output_dir,
                       const ReportHtmlParams& params = {}, ReportPicture* started = nullptr);

/// Text with &, <, >, " and ' replaced by HTML entities.
std::string html_escape(const std::string& text);

}  // namespace arbor
