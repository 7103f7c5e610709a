#include "volume/write_vtu.h"

#include <gtest/gtest.h>
#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/errors.h"
#include "volume_test_util.h"

namespace arbor {
namespace {

TEST(WriteVtu, ReadBackCountsAndCellEntityIds) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string path = test::scratch("vtu") + "/mesh.vtu";
  write_vtu(m, path);
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  ASSERT_EQ(g->GetNumberOfPoints(), m.num_points());
  ASSERT_EQ(g->GetNumberOfCells(), m.num_tets() + m.num_boundary_faces());
  vtkDataArray* ids = g->GetCellData()->GetArray("CellEntityIds");
  ASSERT_NE(ids, nullptr);
  EXPECT_EQ(ids->GetDataType(), VTK_INT);
  int64_t per_id[4] = {0, 0, 0, 0};
  vtkNew<vtkIdList> pts;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
    const int id = static_cast<int>(ids->GetTuple1(c));
    ASSERT_GE(id, 0);
    ASSERT_LE(id, 3);
    ++per_id[id];
    const int type = g->GetCellType(c);
    if (c < m.num_tets()) {
      ASSERT_EQ(type, VTK_TETRA) << c;
      ASSERT_EQ(id, 0) << c;
      g->GetCellPoints(c, pts);
      for (int j = 0; j < 4; ++j) ASSERT_EQ(pts->GetId(j), m.tets[c][j]);
    } else {
      ASSERT_EQ(type, VTK_TRIANGLE) << c;
      const int64_t f = c - m.num_tets();
      ASSERT_EQ(id, m.boundary_labels[f]) << c;
      g->GetCellPoints(c, pts);
      for (int j = 0; j < 3; ++j) ASSERT_EQ(pts->GetId(j), m.boundary_faces[f][j]);
    }
  }
  EXPECT_EQ(per_id[0], m.num_tets());
  for (int id = 1; id <= 3; ++id) {
    EXPECT_EQ(per_id[id], test::count_id(m, id)) << id;
    EXPECT_GT(per_id[id], 0) << id;
  }
  double p[3];
  g->GetPoints()->GetPoint(5, p);
  EXPECT_EQ(Vec3(p[0], p[1], p[2]), m.points[5]);  // double precision kept
}

TEST(WriteVtu, AppendedRawInt32CellsThatVtkReadsWithoutError) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string path = test::scratch("vtu_raw") + "/mesh.vtu";
  write_vtu(m, path);
  // The encoding: appended raw bytes, no compressor, 64-bit block headers, Int32 cells.
  const std::string head = test::vtk_xml_head(path);
  EXPECT_NE(head.find("header_type=\"UInt64\""), std::string::npos) << head;
  EXPECT_EQ(head.find("compressor="), std::string::npos) << head;
  EXPECT_NE(head.find("<AppendedData encoding=\"raw\">"), std::string::npos) << head;
  for (const char* name : {"connectivity", "offsets", "CellEntityIds"})
    EXPECT_TRUE(std::regex_search(
        head, std::regex(std::string("<DataArray type=\"Int32\" Name=\"") + name + "\"")))
        << name << "\n"
        << head;
  // VTK's reader takes it without an error event, with every point and cell as written.
  int errors = 0;
  vtkNew<vtkCallbackCommand> on_error;
  on_error->SetClientData(&errors);
  on_error->SetCallback([](vtkObject*, unsigned long, void* n, void*) { ++*static_cast<int*>(n); });
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->AddObserver(vtkCommand::ErrorEvent, on_error);
  r->SetFileName(path.c_str());
  r->Update();
  EXPECT_EQ(errors, 0);
  vtkUnstructuredGrid* g = r->GetOutput();
  ASSERT_EQ(g->GetNumberOfPoints(), m.num_points());
  ASSERT_EQ(g->GetNumberOfCells(), m.num_tets() + m.num_boundary_faces());
  for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
    double p[3];
    g->GetPoints()->GetPoint(i, p);
    ASSERT_EQ(Vec3(p[0], p[1], p[2]), m.points[i]) << i;
  }
  vtkDataArray* ids = g->GetCellData()->GetArray("CellEntityIds");
  ASSERT_NE(ids, nullptr);
  for (int64_t f = 0; f < m.num_boundary_faces(); ++f)
    ASSERT_EQ(ids->GetTuple1(m.num_tets() + f), m.boundary_labels[f]) << f;
  auto* frame = vtkStringArray::SafeDownCast(g->GetFieldData()->GetAbstractArray("Frame"));
  ASSERT_NE(frame, nullptr);
  EXPECT_EQ(frame->GetValue(0), m.frame);
}

TEST(WriteVtu, UnwritablePathIsIoErrorAndLeavesNoFile) {
  const TetMesh& m = test::small_cylinder_mesh();
  const std::string dir = test::scratch("vtu_bad");
  { std::ofstream(dir + "/plain-file") << "x"; }  // a folder cannot be made through a file
  EXPECT_THROW(write_vtu(m, dir + "/plain-file/mesh.vtu"), IoError);
  std::filesystem::remove(dir + "/plain-file");
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(WriteVtu, InconsistentMeshIsInvalidInput) {
  TetMesh m = test::small_cylinder_mesh();
  m.tets[0][2] = static_cast<int32_t>(m.points.size());
  EXPECT_THROW(write_vtu(m, test::scratch("vtu_inconsistent") + "/mesh.vtu"), InvalidInput);
}

}  // namespace
}  // namespace arbor
