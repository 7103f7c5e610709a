#include "volume/write_simvascular.h"

#include <unistd.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "volume/internal/temp_dir.h"
#include "volume/internal/vtk_xml.h"
#include "volume/surface_names.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

// The boundary faces `faces` (increasing), on their own compact points in order of first
// use, with the SimVascular arrays. `local` (size P, all -1) is scratch, left all -1.
vtkSmartPointer<vtkPolyData> face_set(const TetMesh& m, const std::vector<int32_t>& faces,
                                      std::vector<int32_t>& local) {
  std::vector<Vec3> points;
  std::vector<int32_t> global_node, corners, face_id, element_id;
  corners.reserve(3 * faces.size());
  face_id.reserve(faces.size());
  element_id.reserve(faces.size());
  for (int32_t f : faces) {
    for (int32_t v : m.boundary_faces[f]) {
      if (local[v] < 0) {
        local[v] = static_cast<int32_t>(points.size());
        points.push_back(m.points[v]);
        global_node.push_back(v + 1);
      }
      corners.push_back(local[v]);
    }
    face_id.push_back(m.boundary_labels[f]);
    element_id.push_back(m.boundary_face_tet[f] + 1);
  }
  for (int32_t g : global_node) local[g - 1] = -1;
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(vtk_xml::make_points(points));
  pd->SetPolys(vtk_xml::cells(corners.data(), static_cast<int64_t>(face_id.size()), 3));
  pd->GetPointData()->AddArray(vtk_xml::int_array("GlobalNodeID", global_node));
  pd->GetCellData()->AddArray(vtk_xml::int_array("ModelFaceID", face_id));
  pd->GetCellData()->AddArray(vtk_xml::int_array("GlobalElementID", element_id));
  return pd;
}

void write_polydata(vtkPolyData* pd, const fs::path& path, const std::string& frame) {
  auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  vtk_xml::write(w, pd, path.string(), frame);
}

}  // namespace

void write_simvascular(const TetMesh& m, const std::string& dir, int32_t inlet_id) {
  validate_tet_mesh(m, dir);
  const std::vector<int32_t> ids = boundary_ids(m);
  check_inlet_id(ids, inlet_id, dir);
  if (ids.empty() || ids.front() != 1)
    throw InvalidInput(dir + ": the mesh has no wall faces (surface id 1)");
  StageLog log("volume: write " + dir + "/");
  const fs::path target = fs::path(dir).lexically_normal();
  const fs::path final_dir = target.filename().empty() ? target.parent_path() : target;
  detail::TempDir tmp(final_dir);
  ensure_directory((tmp.path() / "mesh-surfaces").string());

  {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->SetPoints(vtk_xml::make_points(m.points));
    grid->SetCells(VTK_TETRA, vtk_xml::cells(m.tets.front().data(), m.num_tets(), 4));
    std::vector<int32_t> node_ids(static_cast<size_t>(m.num_points()));
    std::iota(node_ids.begin(), node_ids.end(), 1);
    std::vector<int32_t> element_ids(static_cast<size_t>(m.num_tets()));
    std::iota(element_ids.begin(), element_ids.end(), 1);
    grid->GetPointData()->AddArray(vtk_xml::int_array("GlobalNodeID", node_ids));
    grid->GetCellData()->AddArray(vtk_xml::int_array("GlobalElementID", element_ids));
    grid->GetCellData()->AddArray(
        vtk_xml::int_array("ModelRegionID", std::vector<int32_t>(element_ids.size(), 1)));
    auto w = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    vtk_xml::write(w, grid, (tmp.path() / "mesh-complete.mesh.vtu").string(), m.frame);
  }
  // The faces of each id in increasing order (ids[g]'s faces are by_id[g]), in one pass.
  std::vector<std::vector<int32_t>> by_id(ids.size());
  for (int32_t f = 0; f < static_cast<int32_t>(m.num_boundary_faces()); ++f)
    by_id[static_cast<size_t>(std::lower_bound(ids.begin(), ids.end(), m.boundary_labels[f]) -
                              ids.begin())]
        .push_back(f);
  std::vector<int32_t> all(static_cast<size_t>(m.num_boundary_faces()));
  std::iota(all.begin(), all.end(), 0);
  std::vector<int32_t> local(static_cast<size_t>(m.num_points()), -1);
  write_polydata(face_set(m, all, local), tmp.path() / "mesh-complete.exterior.vtp", m.frame);
  write_polydata(face_set(m, by_id.front(), local), tmp.path() / "walls_combined.vtp", m.frame);
  for (size_t g = 0; g < ids.size(); ++g)
    write_polydata(face_set(m, by_id[g], local),
                   tmp.path() / "mesh-surfaces" / (surface_name(ids[g], inlet_id) + ".vtp"),
                   m.frame);
  tmp.commit(final_dir);
  log.finish(std::to_string(ids.size()) + " surfaces");
}

}  // namespace arbor
