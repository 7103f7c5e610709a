#include "volume/write_vtu.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "core/log.h"
#include "volume/internal/vtk_xml.h"

namespace arbor {

void write_vtu(const TetMesh& m, const std::string& path) {
  validate_tet_mesh(m, path);
  StageLog log("volume: write " + path);
  const int64_t nt = m.num_tets(), nf = m.num_boundary_faces();
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfTuples(nt + nf + 1);
  auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
  conn->SetNumberOfTuples(4 * nt + 3 * nf);
  auto types = vtkSmartPointer<vtkUnsignedCharArray>::New();
  types->SetNumberOfTuples(nt + nf);
  std::vector<int32_t> ids(static_cast<size_t>(nt + nf), 0);
  vtkIdType o = 0;
  for (int64_t t = 0; t < nt; ++t) {
    offsets->SetValue(t, o);
    for (int j = 0; j < 4; ++j) conn->SetValue(o++, m.tets[t][j]);
    types->SetValue(t, VTK_TETRA);
  }
  for (int64_t f = 0; f < nf; ++f) {
    offsets->SetValue(nt + f, o);
    for (int j = 0; j < 3; ++j) conn->SetValue(o++, m.boundary_faces[f][j]);
    types->SetValue(nt + f, VTK_TRIANGLE);
    ids[nt + f] = m.boundary_labels[f];
  }
  offsets->SetValue(nt + nf, o);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, conn);

  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(vtk_xml::make_points(m.points));
  grid->SetCells(types, cells);
  grid->GetCellData()->AddArray(vtk_xml::int_array("CellEntityIds", ids));
  auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  vtk_xml::write(writer, grid, path, m.frame);
  log.finish(std::to_string(nt) + " tets, " + std::to_string(nf) + " boundary triangles");
}

}  // namespace arbor
