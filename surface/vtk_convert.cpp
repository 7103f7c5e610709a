#include "surface/vtk_convert.h"

#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkTriangleFilter.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/errors.h"

namespace arbor {

vtkSmartPointer<vtkPolyData> to_vtk(const TriMesh& mesh) {
  // Filled through the arrays' memory (a Vec3 is three packed doubles), not point by point.
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  const vtkIdType nv = mesh.num_vertices(), nt = mesh.num_triangles();
  auto coords = vtkSmartPointer<vtkDoubleArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(nv);
  if (nv > 0)
    std::memcpy(coords->GetPointer(0), mesh.points.data(),
                3 * sizeof(double) * static_cast<size_t>(nv));
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(coords);

  auto offsets = vtkSmartPointer<vtkCellArray::ArrayType64>::New();
  auto conn = vtkSmartPointer<vtkCellArray::ArrayType64>::New();
  offsets->SetNumberOfValues(nt + 1);
  conn->SetNumberOfValues(3 * nt);
  vtkTypeInt64* o = offsets->GetPointer(0);
  vtkTypeInt64* c = nt > 0 ? conn->GetPointer(0) : nullptr;
  for (vtkIdType t = 0; t < nt; ++t) {
    o[t] = 3 * t;
    for (int k = 0; k < 3; ++k) c[3 * t + k] = mesh.triangles[t][k];
  }
  o[nt] = 3 * nt;
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->SetData(offsets, conn);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  if (mesh.has_labels()) {
    auto ids = vtkSmartPointer<vtkIntArray>::New();
    ids->SetName("CellEntityIds");
    ids->SetNumberOfComponents(1);
    ids->SetNumberOfTuples(nt);
    if (nt > 0)
      std::memcpy(ids->GetPointer(0), mesh.face_labels.data(),
                  sizeof(int32_t) * static_cast<size_t>(nt));
    poly->GetCellData()->AddArray(ids);
  }
  return poly;
}

namespace {

// Labels of the cells [first, first + count) of `arr`, checked to be whole numbers.
std::vector<int32_t> read_labels(vtkDataArray* arr, vtkIdType first, vtkIdType count,
                                 const std::string& what) {
  if (arr->GetNumberOfComponents() != 1)
    throw InvalidInput(what + ": cell array CellEntityIds has " +
                       std::to_string(arr->GetNumberOfComponents()) + " components (expected 1)");
  if (arr->GetNumberOfTuples() < first + count)
    throw InvalidInput(what + ": cell array CellEntityIds has " +
                       std::to_string(arr->GetNumberOfTuples()) + " values for " +
                       std::to_string(first + count) + " cells");
  std::vector<int32_t> labels(count);
  for (vtkIdType c = 0; c < count; ++c) {
    const double v = arr->GetComponent(first + c, 0);
    if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 2147483647.0)
      throw InvalidInput(what + ": cell array CellEntityIds value " + std::to_string(v) +
                         " of cell " + std::to_string(first + c) + " is not an Int32 integer");
    labels[c] = static_cast<int32_t>(v);
  }
  return labels;
}

}  // namespace

TriMesh from_vtk(vtkPolyData* poly, const std::string& what) {
  if (poly == nullptr) throw InvalidInput(what + ": no surface (null vtkPolyData)");

  // Triangulate only when needed, so the common all-triangle case keeps its cell order
  // and costs no copy.
  vtkSmartPointer<vtkPolyData> tri = poly;
  vtkIdType cell_offset = poly->GetNumberOfVerts() + poly->GetNumberOfLines();
  bool all_triangles = poly->GetNumberOfStrips() == 0;
  // Point ids come from the file: check them before anything (the triangle filter, our
  // int32 indices) looks up a point, so a corrupt file is an error, not a wild read.
  const vtkIdType n_points = poly->GetNumberOfPoints();
  vtkIdType cell_number = 0;
  for (vtkCellArray* cells : {poly->GetPolys(), poly->GetStrips()}) {
    if (cells == nullptr) continue;
    if (!cells->IsValid())
      throw InvalidInput(what + ": the " +
                         (cells == poly->GetPolys() ? "polygon" : "triangle strip") +
                         " cell array is inconsistent (its offsets do not match its connectivity)");
    const vtkIdType n = cells->GetNumberOfCells();
    auto cell_ids = vtkSmartPointer<vtkIdList>::New();
    for (vtkIdType c = 0; c < n; ++c, ++cell_number) {
      cells->GetCellAtId(c, cell_ids);
      if (cells == poly->GetPolys() && cell_ids->GetNumberOfIds() != 3) all_triangles = false;
      for (vtkIdType k = 0; k < cell_ids->GetNumberOfIds(); ++k) {
        const vtkIdType id = cell_ids->GetId(k);
        if (id < 0 || id >= n_points)
          throw InvalidInput(what + ": cell " + std::to_string(cell_offset + cell_number) +
                             " refers to point " + std::to_string(id) + " but there are " +
                             std::to_string(n_points) + " points");
      }
    }
  }
  if (n_points > std::numeric_limits<int32_t>::max())
    throw InvalidInput(what + ": " + std::to_string(n_points) +
                       " points, more than arbormesh handles (2^31 - 1)");
  if (!all_triangles) {
    auto filter = vtkSmartPointer<vtkTriangleFilter>::New();
    filter->SetInputData(poly);
    filter->PassVertsOff();
    filter->PassLinesOff();
    auto obs = vtkSmartPointer<VtkErrorObserver>::New();
    obs->watch(filter);
    filter->Update();
    if (obs->failed()) throw InvalidInput(what + ": cannot triangulate: " + obs->message());
    tri = filter->GetOutput();
    cell_offset = 0;
  }

  TriMesh mesh;
  vtkPoints* pts = tri->GetPoints();
  const vtkIdType np = pts ? pts->GetNumberOfPoints() : 0;
  mesh.points.resize(np);
  for (vtkIdType i = 0; i < np; ++i) {
    double p[3];
    pts->GetPoint(i, p);
    mesh.points[i] = Vec3(p[0], p[1], p[2]);
  }

  vtkCellArray* polys = tri->GetPolys();
  const vtkIdType nc = polys ? polys->GetNumberOfCells() : 0;
  std::vector<int32_t> labels;
  if (vtkDataArray* arr = tri->GetCellData()->GetArray("CellEntityIds"))
    labels = read_labels(arr, cell_offset, nc, what);

  mesh.triangles.reserve(nc);
  if (!labels.empty()) mesh.face_labels.reserve(nc);
  auto ids = vtkSmartPointer<vtkIdList>::New();
  for (vtkIdType c = 0; c < nc; ++c) {
    polys->GetCellAtId(c, ids);
    if (ids->GetNumberOfIds() != 3) continue;  // cannot happen after the filter
    const Tri t{static_cast<int32_t>(ids->GetId(0)), static_cast<int32_t>(ids->GetId(1)),
                static_cast<int32_t>(ids->GetId(2))};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    mesh.triangles.push_back(t);
    if (!labels.empty()) mesh.face_labels.push_back(labels[c]);
  }
  return mesh;
}

void VtkErrorObserver::watch(vtkObject* object) {
  if (object == nullptr) return;
  object->AddObserver(vtkCommand::ErrorEvent, this);
  object->AddObserver(vtkCommand::WarningEvent, this);
  if (auto* alg = vtkAlgorithm::SafeDownCast(object)) {
    if (vtkExecutive* exec = alg->GetExecutive()) {
      exec->AddObserver(vtkCommand::ErrorEvent, this);
      exec->AddObserver(vtkCommand::WarningEvent, this);
    }
  }
}

void VtkErrorObserver::Execute(vtkObject*, unsigned long event_id, void* call_data) {
  std::string msg = call_data ? static_cast<const char*>(call_data) : "unknown VTK error";
  // VTK formats "ERROR: In <file>, line <n>\n<class> (<ptr>): <text>\n\n": keep the text.
  const size_t colon = msg.find("): ");
  if (colon != std::string::npos) msg = msg.substr(colon + 3);
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  std::string& target = event_id == vtkCommand::ErrorEvent ? errors_ : warnings_;
  if (target.empty()) target = msg;
}

}  // namespace arbor
