// Renders a surface (.vtp/.stl/...) to a PNG, coloured by CellEntityIds when present,
// for looking at what the pipeline produced: tools/render_surface IN.vtp OUT.png [az el].
// Draws on $DISPLAY when it works, else on a private Xvfb (surface/headless_render.h).
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdio>
#include <string>

#include "surface/headless_render.h"

int main(int argc, char** argv) {
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: render_surface IN.vtp|IN.stl OUT.png [azimuth elevation]\n");
    return 2;
  }
  const std::string in = argv[1];
  vtkSmartPointer<vtkPolyData> poly;
  if (in.size() > 4 && in.substr(in.size() - 4) == ".stl") {
    vtkNew<vtkSTLReader> r;
    r->SetFileName(in.c_str());
    r->Update();
    poly = r->GetOutput();
  } else {
    vtkNew<vtkXMLPolyDataReader> r;
    r->SetFileName(in.c_str());
    r->Update();
    poly = r->GetOutput();
  }
  if (!poly || poly->GetNumberOfCells() == 0) {
    std::fprintf(stderr, "render_surface: %s: no cells\n", in.c_str());
    return 2;
  }
  arbor::RenderParams params;
  if (argc == 5) {
    params.views[0].azimuth_deg = std::stod(argv[3]);
    params.views[0].elevation_deg = std::stod(argv[4]);
  }
  const std::string why = arbor::render_png_headless(*poly, argv[2], params);
  if (!why.empty()) {
    std::fprintf(stderr, "render_surface: %s: %s\n", argv[2], why.c_str());
    return 3;
  }
  return 0;
}
