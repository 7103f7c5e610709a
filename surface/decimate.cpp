#include "surface/decimate.h"

#include <vtkDecimatePro.h>
#include <vtkQuadricDecimation.h>

#include <string>

#include "core/errors.h"
#include "core/mesh_check.h"
#include "core/select.h"
#include "surface/vtk_convert.h"

namespace arbor {
namespace {

TriMesh run_filter(const TriMesh& mesh, double target, DecimateMethod method) {
  vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  vtkSmartPointer<vtkPolyDataAlgorithm> f;
  if (method == DecimateMethod::quadric) {
    auto q = vtkSmartPointer<vtkQuadricDecimation>::New();
    q->SetTargetReduction(target);
    q->VolumePreservationOn();
    q->AttributeErrorMetricOff();
    f = q;
  } else {
    auto d = vtkSmartPointer<vtkDecimatePro>::New();
    d->SetTargetReduction(target);
    d->PreserveTopologyOn();
    d->SplittingOff();
    d->BoundaryVertexDeletionOff();
    d->SetMaximumError(VTK_DOUBLE_MAX);
    f = d;
  }
  obs->watch(f);
  f->SetInputData(poly);
  f->Update();
  if (obs->failed()) throw StageError("decimate_surface: " + obs->message());
  TriMesh out = from_vtk(f->GetOutput(), "decimated surface");
  out.face_labels.clear();
  return compact_vertices(out);
}

bool one_closed_manifold(const TriMesh& m) {
  if (m.triangles.empty()) return false;
  try {
    const MeshReport r = check_mesh(m, "decimated surface");
    return r.closed && r.components == 1;
  } catch (const InvalidInput&) {
    return false;
  }
}

}  // namespace

TriMesh decimate_surface(const TriMesh& mesh, double target_reduction, const DecimateParams& p) {
  if (!(target_reduction >= 0.0 && target_reduction < 1.0))
    throw InvalidInput("decimate_surface: target_reduction " + std::to_string(target_reduction) +
                       " must be in [0, 1)");
  const MeshReport in = check_mesh(mesh, "decimate_surface input");
  if (!in.closed || in.components != 1)
    throw InvalidInput("decimate_surface: the input must be one closed manifold component (" +
                       std::to_string(in.components) + " components, " +
                       std::to_string(in.border_edges) + " border edges)");
  TriMesh m = run_filter(mesh, target_reduction, p.method);
  if (!one_closed_manifold(m) && p.method == DecimateMethod::quadric)
    m = run_filter(mesh, target_reduction, DecimateMethod::pro);
  if (!one_closed_manifold(m))
    throw StageError(
        "decimate_surface: the decimated surface is not one closed manifold component");
  return m;
}

}  // namespace arbor
