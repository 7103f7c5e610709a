// Rendering where there may be no display. Debian's VTK 9.1 has neither EGL nor OSMesa:
// it draws through GLX, and aborts the whole process when no X server answers. So the
// picture is drawn in a child process (whatever happens to it, the caller carries on), on
// $DISPLAY when that works, else on a private Xvfb server started and stopped here.
#pragma once

#include <memory>
#include <string>

#include "surface/render.h"

namespace arbor {

struct HeadlessParams {
  double timeout_s = 120;   ///< the drawing child is killed after this many seconds
  bool try_display = true;  ///< draw on $DISPLAY first when it is set
  bool try_xvfb = true;     ///< then (or when $DISPLAY is unset) on a private `Xvfb` found on PATH
};

/// Renders `surface` to `png_path` (render_png) in a child process, trying $DISPLAY and
/// then a private Xvfb (-displayfd picks a free display; killed before returning, and
/// when this thread dies). The PNG appears under its final name only when complete.
/// Returns "" on success, otherwise one line saying why there is no picture (for a
/// warning) — rendering failures never throw. Throws InvalidInput for a surface without
/// cells. Costs a fork, about 0.3 s to start Xvfb, and the drawing itself.
std::string render_png_headless(vtkPolyData& surface, const std::string& png_path,
                                const RenderParams& params = {},
                                const HeadlessParams& headless = {});

/// The same picture drawn while the caller goes on: the constructor starts the drawing
/// child (and Xvfb when needed) and returns; finish() waits for it (at most timeout_s
/// from then), tries the next way if it failed, and returns what render_png_headless
/// returns. Destroyed unfinished, the child is killed and no PNG appears. The surface
/// must not change until finish() has returned. Throws InvalidInput for a surface
/// without cells.
class BackgroundRender {
 public:
  BackgroundRender(vtkPolyData& surface, const std::string& png_path,
                   const RenderParams& params = {}, const HeadlessParams& headless = {});
  ~BackgroundRender();
  BackgroundRender(const BackgroundRender&) = delete;
  BackgroundRender& operator=(const BackgroundRender&) = delete;
  std::string finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace arbor
