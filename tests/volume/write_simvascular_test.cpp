#include "volume/write_simvascular.h"

#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>

#include "checks.h"
#include "core/errors.h"
#include "volume_test_util.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

vtkDataArray* int_array(vtkDataSetAttributes* a, const char* name) {
  vtkDataArray* arr = a->GetArray(name);
  EXPECT_NE(arr, nullptr) << name;
  if (arr != nullptr) EXPECT_EQ(arr->GetDataType(), VTK_INT) << name;
  return arr;
}

struct Surface {
  vtkSmartPointer<vtkPolyData> pd;
  std::vector<int> node, face_id, element;  // per point / per cell
  std::vector<std::array<int, 3>> tri;      // global 1-based nodes
};

Surface read_surface(const fs::path& p) {
  Surface s;
  EXPECT_TRUE(fs::exists(p)) << p;
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName(p.c_str());
  r->Update();
  s.pd = r->GetOutput();
  vtkDataArray* node = int_array(s.pd->GetPointData(), "GlobalNodeID");
  vtkDataArray* face = int_array(s.pd->GetCellData(), "ModelFaceID");
  vtkDataArray* elem = int_array(s.pd->GetCellData(), "GlobalElementID");
  if (!node || !face || !elem) return s;
  for (vtkIdType i = 0; i < s.pd->GetNumberOfPoints(); ++i)
    s.node.push_back(static_cast<int>(node->GetTuple1(i)));
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < s.pd->GetNumberOfCells(); ++c) {
    s.face_id.push_back(static_cast<int>(face->GetTuple1(c)));
    s.element.push_back(static_cast<int>(elem->GetTuple1(c)));
    s.pd->GetCellPoints(c, ids);
    EXPECT_EQ(ids->GetNumberOfIds(), 3);
    s.tri.push_back({s.node[ids->GetId(0)], s.node[ids->GetId(1)], s.node[ids->GetId(2)]});
  }
  return s;
}

TEST(WriteSimVascular, FilesArraysAndOneBasedIds) {
  const TetMesh& m = test::small_cylinder_mesh();
  const fs::path dir = fs::path(test::scratch("sv")) / "mesh-complete";
  write_simvascular(m, dir.string(), 3);

  // Volume: tets only, GlobalNodeID 1..P, GlobalElementID 1..T, ModelRegionID 1.
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName((dir / "mesh-complete.mesh.vtu").c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  ASSERT_EQ(g->GetNumberOfPoints(), m.num_points());
  ASSERT_EQ(g->GetNumberOfCells(), m.num_tets());
  vtkDataArray* gnode = int_array(g->GetPointData(), "GlobalNodeID");
  vtkDataArray* gelem = int_array(g->GetCellData(), "GlobalElementID");
  vtkDataArray* region = int_array(g->GetCellData(), "ModelRegionID");
  ASSERT_TRUE(gnode && gelem && region);
  for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) ASSERT_EQ(gnode->GetTuple1(i), i + 1);
  std::vector<std::array<int32_t, 4>> tets_by_id(m.tets.size());
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
    ASSERT_EQ(gelem->GetTuple1(c), c + 1);
    ASSERT_EQ(region->GetTuple1(c), 1);
    ASSERT_EQ(g->GetCellType(c), VTK_TETRA);
    g->GetCellPoints(c, ids);
    for (int j = 0; j < 4; ++j) tets_by_id[c][j] = static_cast<int32_t>(ids->GetId(j)) + 1;
  }

  // Exterior: every boundary face once, ids 1-based, GlobalElementID = a tet with the face.
  const Surface ext = read_surface(dir / "mesh-complete.exterior.vtp");
  ASSERT_EQ(static_cast<int64_t>(ext.tri.size()), m.num_boundary_faces());
  std::vector<test::FaceKey> keys;
  for (size_t c = 0; c < ext.tri.size(); ++c) {
    const int e = ext.element[c];
    ASSERT_GE(e, 1);
    ASSERT_LE(e, m.num_tets());
    const Tri f{ext.tri[c][0], ext.tri[c][1], ext.tri[c][2]};
    ASSERT_TRUE(test::tet_has_face(tets_by_id[e - 1], f)) << "exterior face " << c;
    ASSERT_GE(ext.face_id[c], 1);
    ASSERT_LE(ext.face_id[c], 3);
    keys.push_back(test::sorted_key(f[0] - 1, f[1] - 1, f[2] - 1));
  }
  std::sort(keys.begin(), keys.end());
  EXPECT_TRUE(keys == test::boundary_keys(m));
  for (int n : ext.node) {
    ASSERT_GE(n, 1);
    ASSERT_LE(n, m.num_points());
  }

  // Walls and per-face files.
  const Surface walls = read_surface(dir / "walls_combined.vtp");
  EXPECT_EQ(static_cast<int64_t>(walls.tri.size()), test::count_id(m, 1));
  for (int id : walls.face_id) EXPECT_EQ(id, 1);
  const std::pair<const char*, int> faces[] = {
      {"wall.vtp", 1}, {"inlet.vtp", 3}, {"outlet_2.vtp", 2}};
  size_t total = 0;
  for (const auto& [name, id] : faces) {
    const Surface s = read_surface(dir / "mesh-surfaces" / name);
    EXPECT_EQ(static_cast<int64_t>(s.tri.size()), test::count_id(m, id)) << name;
    EXPECT_GT(s.tri.size(), 0u) << name;
    total += s.tri.size();
    for (size_t c = 0; c < s.tri.size(); ++c) {
      ASSERT_EQ(s.face_id[c], id) << name;
      const Tri f{s.tri[c][0], s.tri[c][1], s.tri[c][2]};
      ASSERT_TRUE(test::tet_has_face(tets_by_id[s.element[c] - 1], f)) << name << " face " << c;
    }
  }
  EXPECT_EQ(static_cast<int64_t>(total), m.num_boundary_faces());
  // Nothing else in the folder, and no temporary folder left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) ++entries, (void)e;
  EXPECT_EQ(entries, 4);
  int siblings = 0;
  for (const auto& e : fs::directory_iterator(dir.parent_path())) ++siblings, (void)e;
  EXPECT_EQ(siblings, 1);
  // Appended raw binary, uncompressed, as write_vtu (the readers above took it).
  for (const char* name : {"mesh-complete.mesh.vtu", "mesh-complete.exterior.vtp",
                           "walls_combined.vtp", "mesh-surfaces/inlet.vtp"}) {
    const std::string head = test::vtk_xml_head((dir / name).string());
    EXPECT_EQ(head.find("compressor="), std::string::npos) << name;
    EXPECT_NE(head.find("<AppendedData encoding=\"raw\">"), std::string::npos) << name;
  }
}

TEST(WriteSimVascular, ReplacesAnExistingFolderWhole) {
  const TetMesh& m = test::small_cylinder_mesh();
  const fs::path dir = fs::path(test::scratch("sv_replace")) / "mesh-complete";
  fs::create_directories(dir / "mesh-surfaces");
  std::ofstream(dir / "stale.txt") << "old";
  std::ofstream(dir / "mesh-surfaces" / "outlet_9.vtp") << "old";
  write_simvascular(m, dir.string(), -1);
  EXPECT_FALSE(fs::exists(dir / "stale.txt"));
  EXPECT_FALSE(fs::exists(dir / "mesh-surfaces" / "outlet_9.vtp"));
  EXPECT_TRUE(fs::exists(dir / "mesh-surfaces" / "outlet_2.vtp"));
  EXPECT_TRUE(fs::exists(dir / "mesh-surfaces" / "outlet_3.vtp"));
  EXPECT_FALSE(fs::exists(dir / "mesh-surfaces" / "inlet.vtp"));
  int siblings = 0;
  for (const auto& e : fs::directory_iterator(dir.parent_path())) ++siblings, (void)e;
  EXPECT_EQ(siblings, 1);
}

TEST(WriteSimVascular, BadInput) {
  const TetMesh& m = test::small_cylinder_mesh();
  const fs::path base = test::scratch("sv_bad");
  EXPECT_THROW(write_simvascular(m, (base / "a").string(), 5), InvalidInput);
  { std::ofstream(base / "plain-file") << "x"; }  // a folder cannot be made through a file
  EXPECT_THROW(write_simvascular(m, (base / "plain-file" / "a").string(), 2), IoError);
  fs::remove(base / "plain-file");
  TetMesh no_wall = m;
  for (int32_t& l : no_wall.boundary_labels)
    if (l == 1) l = 4;
  EXPECT_THROW(write_simvascular(no_wall, (base / "b").string(), 2), InvalidInput);
  EXPECT_TRUE(fs::is_empty(base));
}

}  // namespace
}  // namespace arbor
