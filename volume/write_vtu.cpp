#include "volume/write_vtu.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <vector>

#include "core/log.h"
#include "volume/internal/vtk_xml.h"

namespace arbor {

void write_vtu(const TetMesh& m, const std::string& path) {
  validate_tet_mesh(m, path);
  StageLog log("volume: write " + path);
  const int64_t nt = m.num_tets(), nf = m.num_boundary_faces();
  static_assert(sizeof(m.tets[0]) == 4 * sizeof(int32_t) && sizeof(Tri) == 3 * sizeof(int32_t),
                "tets and triangles must be packed int32");
  vtkSmartPointer<vtkCellArray> cells =
      vtk_xml::cells({{m.tets.front().data(), nt, 4},
                      {nf > 0 ? m.boundary_faces.front().data() : nullptr, nf, 3}});
  auto types = vtkSmartPointer<vtkUnsignedCharArray>::New();
  types->SetNumberOfTuples(nt + nf);
  unsigned char* type = types->GetPointer(0);
  std::fill(type, type + nt, static_cast<unsigned char>(VTK_TETRA));
  std::fill(type + nt, type + nt + nf, static_cast<unsigned char>(VTK_TRIANGLE));
  std::vector<int32_t> ids(static_cast<size_t>(nt + nf), 0);
  std::copy(m.boundary_labels.begin(), m.boundary_labels.end(), ids.begin() + nt);

  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(vtk_xml::make_points(m.points));
  grid->SetCells(types, cells);
  grid->GetCellData()->AddArray(vtk_xml::int_array("CellEntityIds", ids));
  auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  vtk_xml::write(writer, grid, path, m.frame);
  log.finish(std::to_string(nt) + " tets, " + std::to_string(nf) + " boundary triangles");
}

}  // namespace arbor
