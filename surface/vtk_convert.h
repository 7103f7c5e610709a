// TriMesh <-> vtkPolyData, and capture of VTK error events at the module boundary.
// The only surface header that names VTK types.
#pragma once

#include <vtkCommand.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <string>

#include "core/tri_mesh.h"

namespace arbor {

/// A vtkPolyData with double points, one triangle cell per triangle (same order) and,
/// when the mesh has labels, the Int32 cell array "CellEntityIds". O(V + T).
vtkSmartPointer<vtkPolyData> to_vtk(const TriMesh& mesh);

/// The triangles of `poly` as a TriMesh. Polygons and strips are triangulated
/// (vtkTriangleFilter), vertices and lines are ignored, triangles that repeat a vertex
/// are dropped. The cell array "CellEntityIds" (any integer type, or a real type holding
/// whole numbers) becomes face_labels. Points are kept as they are (no merging, no
/// compaction). Throws InvalidInput naming `what` for a null input, a CellEntityIds array
/// with several components or non-integer values. Does not call validate_mesh.
/// O(V + T).
TriMesh from_vtk(vtkPolyData* poly, const std::string& what);

/// Collects the ErrorEvent messages of the VTK objects it watches, so that readers,
/// writers and filters can be checked after Update() and their failures rethrown as
/// arbor errors (and are not printed by VTK's output window).
/// Usage: auto obs = VtkErrorObserver::New(); obs->watch(reader); ... if (obs->failed()) ...
class VtkErrorObserver : public vtkCommand {
 public:
  static VtkErrorObserver* New() { return new VtkErrorObserver; }
  /// Observes ErrorEvent (and WarningEvent, recorded separately) on `object` and on its
  /// executive when it is an algorithm.
  void watch(vtkObject* object);
  void Execute(vtkObject* caller, unsigned long event_id, void* call_data) override;
  bool failed() const { return !errors_.empty(); }
  /// The first error message, without VTK's "ERROR: In file, line" prefix.
  const std::string& message() const { return errors_; }
  const std::string& warnings() const { return warnings_; }
  void clear() { errors_.clear(), warnings_.clear(); }

 private:
  VtkErrorObserver() = default;
  std::string errors_, warnings_;
};

}  // namespace arbor
