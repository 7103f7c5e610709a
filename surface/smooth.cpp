#include "surface/smooth.h"

#include <vtkPoints.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.h"
#include "core/log.h"
#include "surface/undo_crossings.h"
#include "surface/vtk_convert.h"

namespace arbor {

SmoothingMethod parse_smoothing_method(const std::string& name) {
  if (name == "volume_conserving") return SmoothingMethod::volume_conserving;
  if (name == "windowed_sinc") return SmoothingMethod::windowed_sinc;
  if (name == "none") return SmoothingMethod::none;
  throw InvalidInput("smoothing method: \"" + name +
                     "\" is not one of volume_conserving, windowed_sinc, none");
}

std::string smoothing_method_name(SmoothingMethod m) {
  switch (m) {
    case SmoothingMethod::volume_conserving:
      return "volume_conserving";
    case SmoothingMethod::windowed_sinc:
      return "windowed_sinc";
    case SmoothingMethod::none:
      return "none";
  }
  return "none";
}

SmoothSummary smooth_surface(TriMesh& mesh, const SmoothParams& p,
                             const std::vector<char>* pinned) {
  if (p.iterations < 0)
    throw InvalidInput("smoothing: iterations " + std::to_string(p.iterations) + " is negative");
  if (!(p.relaxation > 0 && p.relaxation <= 1))
    throw InvalidInput("smoothing: relaxation " + std::to_string(p.relaxation) +
                       " is not in (0, 1]");
  if (!(p.passband > 0 && p.passband <= 2))
    throw InvalidInput("smoothing: passband " + std::to_string(p.passband) + " is not in (0, 2]");
  SmoothSummary out;
  if (p.method == SmoothingMethod::none || p.iterations == 0) return out;
  validate_mesh(mesh, "smoothing");
  if (pinned && static_cast<int64_t>(pinned->size()) != mesh.num_vertices())
    throw InvalidInput("smoothing: " + std::to_string(pinned->size()) + " pinned flags for " +
                       std::to_string(mesh.num_vertices()) + " vertices");
  StageLog log("smoothing (" + smoothing_method_name(p.method) + ")");
  const Topology topo = build_topology(mesh);
  const std::vector<Vec3> before = mesh.points;
  std::string detail;
  if (p.method == SmoothingMethod::volume_conserving) {
    out.moves = volume_conserving_smooth(mesh, topo, p.iterations, p.relaxation, pinned);
    detail = std::to_string(p.iterations) + " sweeps over " + std::to_string(out.moves.edges) +
             " edges, " + std::to_string(out.moves.undone) + " moves undone";
  } else {
    windowed_sinc_smooth(mesh, p);
    if (pinned)
      for (int32_t v = 0; v < mesh.num_vertices(); ++v)
        if ((*pinned)[v]) mesh.points[v] = before[v];
    detail = std::to_string(p.iterations) + " iterations, pass band " + std::to_string(p.passband);
  }
  if (p.undo_crossings) {
    out.crossings = undo_crossings(mesh, topo, before, "smoothed surface");
    if (out.crossings.crossings > 0)
      detail += "; " + std::to_string(out.crossings.crossings) +
                " crossing triangle pairs undone by restoring " +
                std::to_string(out.crossings.vertices_restored) + " vertices";
  }
  log.finish(detail);
  return out;
}

void windowed_sinc_smooth(TriMesh& mesh, const SmoothParams& p) {
  vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
  auto f = vtkSmartPointer<vtkWindowedSincPolyDataFilter>::New();
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  obs->watch(f);
  f->SetInputData(poly);
  f->SetNumberOfIterations(p.iterations);
  f->SetPassBand(p.passband);
  f->NormalizeCoordinatesOn();
  f->BoundarySmoothingOff();
  f->FeatureEdgeSmoothingOff();
  f->NonManifoldSmoothingOn();
  f->Update();
  if (obs->failed()) throw StageError("smoothing (windowed_sinc): " + obs->message());
  vtkPoints* pts = f->GetOutput()->GetPoints();
  if (pts == nullptr || pts->GetNumberOfPoints() != mesh.num_vertices())
    throw StageError("smoothing (windowed_sinc): the filter changed the number of points");
  for (int32_t i = 0; i < mesh.num_vertices(); ++i) {
    double x[3];
    pts->GetPoint(i, x);
    mesh.points[i] = Vec3(x[0], x[1], x[2]);
  }
}

}  // namespace arbor
