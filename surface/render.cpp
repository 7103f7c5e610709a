#include "surface/render.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace arbor {

std::array<double, 3> label_colour(int32_t id) {
  if (id == 1) return {0.82, 0.82, 0.82};
  // Hues spread by the golden angle: consecutive ids never look alike, and the sequence
  // does not repeat within any practical number of outlets.
  const double hue = std::fmod(0.03 + 0.618033988749895 * static_cast<double>(id - 2), 1.0);
  const double h = (hue < 0 ? hue + 1 : hue) * 6.0, s = 0.8, v = 0.92;
  const int sector = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f),
               t = v * (1 - s * (1 - f));
  switch (sector) {
    case 0:
      return {v, t, p};
    case 1:
      return {q, v, p};
    case 2:
      return {p, v, t};
    case 3:
      return {p, q, v};
    case 4:
      return {t, p, v};
    default:
      return {v, p, q};
  }
}

std::string label_colour_hex(int32_t id) {
  const auto c = label_colour(id);
  char s[8];
  std::snprintf(s, sizeof s, "#%02x%02x%02x", static_cast<int>(std::lround(c[0] * 255)),
                static_cast<int>(std::lround(c[1] * 255)),
                static_cast<int>(std::lround(c[2] * 255)));
  return s;
}

std::vector<RenderView> principal_views(const vtkPolyData& surface) {
  vtkPoints* pts = const_cast<vtkPolyData&>(surface).GetPoints();
  const vtkIdType n = pts ? pts->GetNumberOfPoints() : 0;
  RenderView a, b;
  a.title = "view 1";
  b.title = "view 2";
  if (n < 3) return {a, b};
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (vtkIdType i = 0; i < n; ++i) mean += Eigen::Vector3d(pts->GetPoint(i));
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (vtkIdType i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(pts->GetPoint(i)) - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
  // Eigenvector signs are arbitrary; fix them so the same shape gives the same picture.
  auto canonical = [](Eigen::Vector3d v) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(v[i]) > std::abs(v[k])) k = i;
    return v[k] < 0 ? Eigen::Vector3d(-v) : v;
  };
  const Eigen::Vector3d e0 = canonical(eig.eigenvectors().col(0));
  const Eigen::Vector3d e1 = canonical(eig.eigenvectors().col(1));
  const Eigen::Vector3d e2 = canonical(eig.eigenvectors().col(2));
  // Tilted by 25 degrees along the long axis, one view from each end: caps at the ends of
  // tubes that run along that axis show as ellipses instead of edge-on lines.
  const double t = 25.0 * M_PI / 180.0;
  a.direction = std::cos(t) * e0 + std::sin(t) * e2;
  a.up = e2;
  b.direction = std::cos(t) * e1 - std::sin(t) * e2;
  b.up = e2;
  return {a, b};
}

void render_png(vtkPolyData& surface, const std::string& png_path, const RenderParams& params) {
  AtomicOutput out(png_path);
  render_png_direct(surface, out.temp_path(), params);
  out.commit();
}

void render_png_direct(vtkPolyData& surface, const std::string& png_path,
                       const RenderParams& params) {
  if (surface.GetNumberOfCells() == 0)
    throw InvalidInput(png_path + ": the surface to render has no cells");
  if (params.views.empty()) throw InvalidInput(png_path + ": no view to render");

  // Colours per cell from CellEntityIds, on a shallow copy (the caller's data is left alone).
  vtkNew<vtkPolyData> poly;
  poly->ShallowCopy(&surface);
  vtkDataArray* ids = surface.GetCellData()->GetArray("CellEntityIds");
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  if (ids) {
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetName("arbor_colours");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(ids->GetNumberOfTuples());
    for (vtkIdType c = 0; c < ids->GetNumberOfTuples(); ++c) {
      const auto col = label_colour(static_cast<int32_t>(ids->GetTuple1(c)));
      for (int k = 0; k < 3; ++k)
        rgb->SetValue(3 * c + k, static_cast<unsigned char>(std::lround(col[k] * 255)));
    }
    poly->GetCellData()->AddArray(rgb);
    mapper->SetScalarModeToUseCellFieldData();
    mapper->SelectColorArray("arbor_colours");
    mapper->SetColorModeToDirectScalars();
    mapper->ScalarVisibilityOn();
  } else {
    mapper->ScalarVisibilityOff();
  }

  // Fit the camera to the surface and the labels, so no number falls outside the frame.
  double fit[6];
  poly->GetBounds(fit);
  for (const RenderLabel& l : params.labels)
    for (int k = 0; k < 3; ++k) {
      fit[2 * k] = std::min(fit[2 * k], l.position[k]);
      fit[2 * k + 1] = std::max(fit[2 * k + 1], l.position[k]);
    }

  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetSize(params.width, params.height);
  const size_t nv = params.views.size();
  for (size_t v = 0; v < nv; ++v) {
    const RenderView& view = params.views[v];
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    auto* prop = actor->GetProperty();
    if (!ids) prop->SetColor(0.82, 0.82, 0.82);
    prop->SetAmbient(0.3);  // caps facing away from the light keep a recognisable colour
    prop->SetDiffuse(0.75);
    if (surface.GetNumberOfCells() < params.max_cells_with_edges) {
      prop->EdgeVisibilityOn();
      prop->SetEdgeColor(0.25, 0.25, 0.32);
      prop->SetLineWidth(0.5);
    }
    vtkNew<vtkRenderer> ren;
    ren->AddActor(actor);
    ren->SetBackground(params.background[0], params.background[1], params.background[2]);
    ren->SetViewport(static_cast<double>(v) / nv, 0, static_cast<double>(v + 1) / nv, 1);
    win->AddRenderer(ren);

    vtkCamera* cam = ren->GetActiveCamera();
    if (view.direction.norm() > 0) {
      // Parallel projection fitted tightly to the surface and labels as seen from here.
      const Eigen::Vector3d d = view.direction.normalized();
      Eigen::Vector3d up = view.up - view.up.dot(d) * d;
      if (up.norm() < 1e-9) up = d.unitOrthogonal();
      up.normalize();
      const Eigen::Vector3d right = d.cross(up);
      double lo_r = 1e300, hi_r = -1e300, lo_u = 1e300, hi_u = -1e300;
      auto take = [&](const Eigen::Vector3d& p) {
        lo_r = std::min(lo_r, p.dot(right)), hi_r = std::max(hi_r, p.dot(right));
        lo_u = std::min(lo_u, p.dot(up)), hi_u = std::max(hi_u, p.dot(up));
      };
      vtkPoints* pts = poly->GetPoints();
      for (vtkIdType i = 0; i < pts->GetNumberOfPoints(); ++i)
        take(Eigen::Vector3d(pts->GetPoint(i)));
      for (const RenderLabel& l : params.labels) take(l.position);
      const Eigen::Vector3d box_c(0.5 * (fit[0] + fit[1]), 0.5 * (fit[2] + fit[3]),
                                  0.5 * (fit[4] + fit[5]));
      const Eigen::Vector3d c = box_c + (0.5 * (lo_r + hi_r) - box_c.dot(right)) * right +
                                (0.5 * (lo_u + hi_u) - box_c.dot(up)) * up;
      const double diag =
          std::sqrt((fit[1] - fit[0]) * (fit[1] - fit[0]) + (fit[3] - fit[2]) * (fit[3] - fit[2]) +
                    (fit[5] - fit[4]) * (fit[5] - fit[4]));
      const Eigen::Vector3d eye = c - d * (2 * diag + 1);
      cam->ParallelProjectionOn();
      cam->SetFocalPoint(c.data());
      cam->SetPosition(eye.data());
      cam->SetViewUp(up.data());
      const double aspect = (static_cast<double>(params.width) / nv) / params.height;
      const double half = std::max(0.5 * (hi_u - lo_u), 0.5 * (hi_r - lo_r) / aspect);
      cam->SetParallelScale(1.08 * std::max(half, 1e-6) / params.zoom);
      ren->ResetCameraClippingRange(fit);
    } else {
      ren->ResetCamera(fit);
      if (view.azimuth_deg != 0 || view.elevation_deg != 0) {
        cam->Azimuth(view.azimuth_deg);
        cam->Elevation(view.elevation_deg);
        cam->OrthogonalizeViewUp();
        ren->ResetCamera(fit);
      }
      cam->Zoom(params.zoom);
    }

    for (const RenderLabel& l : params.labels) {
      vtkNew<vtkTextActor> text;
      text->SetInput(l.text.c_str());
      text->GetPositionCoordinate()->SetCoordinateSystemToWorld();
      text->GetPositionCoordinate()->SetValue(l.position.x(), l.position.y(), l.position.z());
      vtkTextProperty* tp = text->GetTextProperty();
      tp->SetFontSize(std::max(12, params.height / 40));
      tp->BoldOn();
      tp->SetColor(0.05, 0.05, 0.05);
      tp->SetJustificationToCentered();
      tp->SetVerticalJustificationToCentered();
      if (l.colour_id != 0) {
        const auto col = label_colour(l.colour_id);
        tp->SetBackgroundColor(col[0], col[1], col[2]);
        tp->SetBackgroundOpacity(1.0);
        tp->FrameOn();
        tp->SetFrameColor(0.05, 0.05, 0.05);
      }
      ren->AddViewProp(text);
    }
    if (!view.title.empty()) {
      vtkNew<vtkTextActor> title;
      title->SetInput(view.title.c_str());
      title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      title->GetPositionCoordinate()->SetValue(0.01, 0.01);
      title->GetTextProperty()->SetFontSize(std::max(12, params.height / 50));
      title->GetTextProperty()->SetColor(0.3, 0.3, 0.3);
      ren->AddViewProp(title);
    }
  }
  win->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png_path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0) throw IoError(png_path + ": cannot write the PNG");
}

}  // namespace arbor
