// Renders a surface (.vtp/.stl/...) to a PNG, coloured by CellEntityIds when present,
// for looking at what the pipeline produced: tools/render_surface IN.vtp OUT.png [az el].
// Needs a display: run under `xvfb-run -a`.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSTLReader.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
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
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  if (auto* ids = poly->GetCellData()->GetArray("CellEntityIds")) {
    double range[2];
    ids->GetRange(range);
    vtkNew<vtkLookupTable> lut;
    const int n = static_cast<int>(range[1] - range[0]) + 1;
    lut->SetNumberOfTableValues(n);
    for (int i = 0; i < n; ++i) {
      const int id = static_cast<int>(range[0]) + i;
      if (id == 1) lut->SetTableValue(i, 0.85, 0.85, 0.85);
      else lut->SetTableValue(i, 0.5 + 0.5 * ((id * 37) % 11) / 10.0, ((id * 53) % 13) / 13.0,
                              ((id * 29) % 7) / 7.0);
    }
    lut->SetTableRange(range);
    lut->Build();
    mapper->SetLookupTable(lut);
    mapper->SetScalarModeToUseCellFieldData();
    mapper->SelectColorArray("CellEntityIds");
    mapper->SetScalarRange(range);
    mapper->ScalarVisibilityOn();
  } else {
    mapper->ScalarVisibilityOff();
  }
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  if (poly->GetNumberOfCells() < 30000) actor->GetProperty()->EdgeVisibilityOn();
  actor->GetProperty()->SetEdgeColor(0.2, 0.2, 0.3);
  actor->GetProperty()->SetLineWidth(0.5);
  vtkNew<vtkRenderer> ren;
  ren->AddActor(actor);
  ren->SetBackground(1, 1, 1);
  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->AddRenderer(ren);
  win->SetSize(1200, 1000);
  ren->ResetCamera();
  if (argc >= 5) {
    ren->GetActiveCamera()->Azimuth(std::stod(argv[3]));
    ren->GetActiveCamera()->Elevation(std::stod(argv[4]));
    ren->ResetCamera();
  }
  ren->GetActiveCamera()->Zoom(1.5);
  win->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->Update();
  vtkNew<vtkPNGWriter> w;
  w->SetFileName(argv[2]);
  w->SetInputConnection(grab->GetOutputPort());
  w->Write();
  return 0;
}
