#include "surface/mesh_io.h"

#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIdList.h>
#include <vtkLongLongArray.h>
#include <vtkPoints.h>
#include <vtkSTLReader.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/shapes.h"
#include "surface/ply_io.h"
#include "surface/vtk_convert.h"
#include "surface_test_util.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

TriMesh labelled_sphere() {
  TriMesh m = make_icosphere(3.0, 3, Vec3(1.5, -2.25, 0.75));
  m.face_labels.resize(m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t)
    m.face_labels[t] = 1 + static_cast<int32_t>(t % 5);
  return m;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Writes `mesh` to dir/full.EXT and the first `keep(size)` bytes of that file to dir/cut.EXT;
// returns the path of the cut file.
template <class Keep>
std::string write_cut_file(const TriMesh& mesh, const std::string& dir, const std::string& ext,
                           Keep keep) {
  write_surface(mesh, dir + "/full." + ext);
  std::ifstream in(dir + "/full." + ext, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = dir + "/cut." + ext;
  write_text(cut, data.substr(0, keep(data.size())));
  return cut;
}

// The read mesh equals `ref` up to a vertex renumbering: every triangle maps onto the
// same triangle (same cyclic order, so same orientation). Points matched within tol.
void expect_same_surface(const TriMesh& ref, const TriMesh& got, double tol,
                         const std::string& what) {
  ASSERT_EQ(got.num_vertices(), ref.num_vertices()) << what;
  ASSERT_EQ(got.num_triangles(), ref.num_triangles()) << what;
  // Match vertices through the triangles (same triangle order in every format).
  std::vector<int32_t> map(got.num_vertices(), -1);
  for (int32_t t = 0; t < ref.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t g = got.triangles[t][k], r = ref.triangles[t][k];
      if (map[g] < 0) map[g] = r;
      ASSERT_EQ(map[g], r) << what << ": triangle " << t << " corner " << k;
    }
  double dev = 0;
  for (int32_t v = 0; v < got.num_vertices(); ++v) {
    ASSERT_GE(map[v], 0) << what;
    dev = std::max(dev, (got.points[v] - ref.points[map[v]]).norm());
  }
  EXPECT_LE(dev, tol) << what;
}

TEST(MeshIo, RoundTripEveryFormat) {
  const std::string dir = test::tmp_dir("io");
  const TriMesh ref = labelled_sphere();
  struct Case {
    const char* ext;
    bool labels;
    double tol;
  } cases[] = {{".stl", false, 1e-6},
               {".vtp", true, 0.0},
               {".vtk", true, 0.0},
               {".obj", false, 1e-5},
               {".ply", true, 0.0}};
  for (const Case& c : cases) {
    const std::string path = dir + "/sphere" + c.ext;
    write_surface(ref, path);
    const TriMesh got = read_surface(path);
    expect_same_surface(ref, got, c.tol, c.ext);
    if (c.labels)
      EXPECT_EQ(got.face_labels, ref.face_labels) << c.ext;
    else
      EXPECT_TRUE(got.face_labels.empty()) << c.ext;
    const MeshReport r = check_mesh(got, path);
    EXPECT_TRUE(r.closed) << c.ext;
    EXPECT_TRUE(r.outward) << c.ext;
    EXPECT_EQ(r.components, 1) << c.ext;
    EXPECT_NEAR(r.volume, signed_volume(ref), 1e-4 * signed_volume(ref)) << c.ext;
  }
  // Upper-case extensions are recognised too.
  write_surface(ref, dir + "/upper.VTP");
  EXPECT_EQ(read_surface(dir + "/upper.VTP").face_labels, ref.face_labels);
}

TEST(MeshIo, StlTriangleSoupIsMergedIntoAClosedSurface) {
  const std::string dir = test::tmp_dir("io");
  const TriMesh ref = make_icosphere(1.0, 3);
  write_surface(ref, dir + "/ico.stl");
  // Binary STL stores 3 separate corners per triangle: 3T points in the file.
  EXPECT_EQ(fs::file_size(dir + "/ico.stl"), 84u + 50u * ref.triangles.size());
  const TriMesh got = read_surface(dir + "/ico.stl");
  EXPECT_EQ(got.num_vertices(), 642);
  EXPECT_EQ(got.num_triangles(), 1280);
  const MeshReport r = check_mesh(got, "ico.stl");
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.euler, 2);
}

TEST(MeshIo, AsciiStlIsRead) {
  const std::string path = test::tmp_dir("io") + "/tet.stl";
  const TriMesh t = make_tetrahedron();
  std::string s = "solid tet\n";
  for (const Tri& f : t.triangles) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = t.points[f[k]];
      s += "   vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
           std::to_string(p.z()) + "\n";
    }
    s += "  endloop\n endfacet\n";
  }
  s += "endsolid tet\n";
  write_text(path, s);
  const TriMesh got = read_surface(path);
  EXPECT_EQ(got.num_vertices(), 4);
  EXPECT_EQ(got.num_triangles(), 4);
  const MeshReport r = check_mesh(got, path);
  EXPECT_TRUE(r.closed && r.outward);
}

TEST(MeshIo, PolygonsAreTriangulatedAndLabelsOfAnyIntegerType) {
  const std::string dir = test::tmp_dir("io");
  // A unit cube of 6 quads, labels 10..15 per quad, as ASCII PLY with uchar labels.
  const char* cube_ply =
      "ply\nformat ascii 1.0\ncomment cube\nelement vertex 8\n"
      "property float x\nproperty float y\nproperty float z\n"
      "element face 6\nproperty list uchar int vertex_indices\nproperty uchar CellEntityIds\n"
      "end_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
      "4 0 3 2 1 10\n4 4 5 6 7 11\n4 0 1 5 4 12\n4 1 2 6 5 13\n4 2 3 7 6 14\n4 3 0 4 7 15\n";
  write_text(dir + "/cube.ply", cube_ply);
  const TriMesh ply = read_surface(dir + "/cube.ply");
  EXPECT_EQ(ply.num_vertices(), 8);
  ASSERT_EQ(ply.num_triangles(), 12);
  for (int t = 0; t < 12; ++t) EXPECT_EQ(ply.face_labels[t], 10 + t / 2);
  MeshReport r = check_mesh(ply, "cube.ply");
  EXPECT_TRUE(r.closed && r.outward);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  EXPECT_NEAR(r.area, 6.0, 1e-12);

  // The same cube as OBJ quads (1-based indices).
  write_text(dir + "/cube.obj",
             "# cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
             "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  const TriMesh obj = read_surface(dir + "/cube.obj");
  EXPECT_EQ(obj.num_triangles(), 12);
  r = check_mesh(obj, "cube.obj");
  EXPECT_TRUE(r.closed && r.outward);
  EXPECT_NEAR(r.volume, 1.0, 1e-6);

  // VTP with quads and an Int64 CellEntityIds array, plus a vertex cell before the polys
  // (cell data covers verts first), written with VTK directly.
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  for (const Vec3& p : ply.points) pts->InsertNextPoint(p.x(), p.y(), p.z());
  const vtkIdType quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                 {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& q : quads) polys->InsertNextCell(4, q);
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType v0 = 0;
  verts->InsertNextCell(1, &v0);
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  poly->SetPolys(polys);
  auto ids = vtkSmartPointer<vtkLongLongArray>::New();
  ids->SetName("CellEntityIds");
  ids->InsertNextValue(99);  // the vertex cell
  for (int q = 0; q < 6; ++q) ids->InsertNextValue(20 + q);
  poly->GetCellData()->AddArray(ids);
  auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  w->SetInputData(poly);
  w->SetFileName((dir + "/cube.vtp").c_str());
  ASSERT_EQ(w->Write(), 1);
  const TriMesh vtp = read_surface(dir + "/cube.vtp");
  ASSERT_EQ(vtp.num_triangles(), 12);
  for (int t = 0; t < 12; ++t) EXPECT_EQ(vtp.face_labels[t], 20 + t / 2);
  r = check_mesh(vtp, "cube.vtp");
  EXPECT_TRUE(r.closed && r.outward);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);

  // from_vtk directly on the all-triangle fast path with verts first.
  const TriMesh direct = from_vtk(to_vtk(labelled_sphere()), "direct");
  EXPECT_EQ(direct.face_labels, labelled_sphere().face_labels);
  EXPECT_EQ(direct.triangles, labelled_sphere().triangles);
}

TEST(MeshIo, BigEndianPlyAndOpenSurfacesAreRead) {
  const std::string dir = test::tmp_dir("io");
  // binary_big_endian: one triangle, double coordinates, int indices, short label.
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar int vertex_indices\nproperty short CellEntityIds\nend_header\n";
  auto put_be = [&](const void* p, int n) {
    const char* c = static_cast<const char*>(p);
    for (int i = n - 1; i >= 0; --i) s.push_back(c[i]);
  };
  const double xyz[9] = {0, 0, 0, 2, 0, 0, 0, 3, 0};
  for (double d : xyz) put_be(&d, 8);
  s.push_back(3);
  for (int32_t i : {0, 1, 2}) put_be(&i, 4);
  const int16_t label = 4;
  put_be(&label, 2);
  write_text(dir + "/tri.ply", s);
  const TriMesh m = read_surface(dir + "/tri.ply");
  ASSERT_EQ(m.num_triangles(), 1);
  EXPECT_EQ(m.face_labels, std::vector<int32_t>{4});
  EXPECT_EQ(m.points[2], Vec3(0, 3, 0));
  EXPECT_DOUBLE_EQ(triangle_area(m, 0), 3.0);

  // Open surfaces are read as they are (closedness is the caller's check).
  const TriMesh tube = make_open_cylinder(1.0, 2.0, 16, 4);
  write_surface(tube, dir + "/tube.vtp");
  const MeshReport r = check_mesh(read_surface(dir + "/tube.vtp"), "tube");
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.border_edges, 32);
}

// Expects `f` to throw InvalidInput (IoError is one) whose message names `path`.
template <class E, class F>
void expect_error_naming(F&& f, const std::string& path, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << what << ": no exception";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": wrong exception type: " << e.what();
  }
}

// The message read_surface(path) throws, as exception type E (IoError / InvalidInput).
template <class E>
std::string read_error(const std::string& path) {
  try {
    read_surface(path);
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

// One test per bad input (docs/errors.md), each with its exact message.
std::string bad_dir() { return test::tmp_dir("io_bad"); }

TEST(MeshIoBadInput, MissingFile) {
  const std::string p = bad_dir() + "/missing.vtp";
  EXPECT_EQ(read_error<IoError>(p), p + ": no such file");
}

TEST(MeshIoBadInput, UnsupportedExtension) {
  const std::string p = bad_dir() + "/points.xyz";
  write_text(p, "0 0 0\n");
  EXPECT_EQ(
      read_error<IoError>(p),
      p + ": unsupported surface extension \".xyz\" (expected .stl, .vtp, .vtk, .obj or .ply)");
}

TEST(MeshIoBadInput, Folder) {
  const std::string p = bad_dir() + "/folder.vtp";
  fs::create_directories(p);
  EXPECT_EQ(read_error<IoError>(p), p + ": is a folder, not a surface file");
}

class MeshIoEmptyFile : public ::testing::TestWithParam<const char*> {};
TEST_P(MeshIoEmptyFile, IsAnIoError) {
  const std::string p = bad_dir() + "/empty" + GetParam();
  write_text(p, "");
  EXPECT_EQ(read_error<IoError>(p), p + ": the file is empty (0 bytes)");
}
INSTANTIATE_TEST_SUITE_P(Formats, MeshIoEmptyFile,
                         ::testing::Values(".stl", ".vtp", ".vtk", ".obj", ".ply"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           return std::string(i.param + 1);
                         });

const char* kGarbage = "this is not a surface file\n\x01\x02\x03 1 2 3 garbage garbage\n";

TEST(MeshIoBadInput, GarbageStl) {
  const std::string p = bad_dir() + "/garbage.stl";
  write_text(p, kGarbage);
  EXPECT_EQ(read_error<IoError>(p),
            p + ": not an STL file (binary bytes, and 53 bytes are shorter than a binary STL "
                "header of 84)");
}

TEST(MeshIoBadInput, GarbageVtp) {
  const std::string p = bad_dir() + "/garbage.vtp";
  write_text(p, kGarbage);
  EXPECT_EQ(read_error<IoError>(p), p + ": not a VTK XML PolyData (.vtp) file");
}

TEST(MeshIoBadInput, GarbageVtk) {
  const std::string p = bad_dir() + "/garbage.vtk";
  write_text(p, kGarbage);
  EXPECT_EQ(read_error<IoError>(p),
            p +
                ": not a legacy VTK file holding POLYDATA (Unrecognized file type: "
                "this is not a surface file for file: " +
                p + ")");
}

TEST(MeshIoBadInput, GarbageObjHoldsNoTriangles) {
  const std::string p = bad_dir() + "/garbage.obj";
  write_text(p, kGarbage);
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": the surface is empty (no triangles)");
}

TEST(MeshIoBadInput, GarbagePly) {
  const std::string p = bad_dir() + "/garbage.ply";
  write_text(p, kGarbage);
  EXPECT_EQ(read_error<IoError>(p), p + ": not a PLY file (the first line is not \"ply\")");
}

TEST(MeshIoBadInput, TruncatedBinaryStl) {
  // VTK read the triangles that were there and gave an open surface (found by the
  // one-test-per-bad-input table, tests/workflows/bad_input_test.cpp).
  const std::string dir = bad_dir();
  write_cut_file(make_icosphere(1.0, 2), dir, "stl", [](size_t n) { return n - 10; });
  EXPECT_EQ(read_error<IoError>(dir + "/cut.stl"),
            dir +
                "/cut.stl: binary STL announces 320 triangles (16084 bytes) but the file has 16074 "
                "bytes (truncated?)");
}

TEST(MeshIoBadInput, TruncatedBinaryLegacyVtk) {
  // VTK printed "Error reading binary data!" on stderr and returned part of the surface.
  const std::string dir = bad_dir();
  write_cut_file(make_icosphere(1.0, 2), dir, "vtk", [](size_t n) { return n / 2; });
  EXPECT_EQ(read_error<IoError>(dir + "/cut.vtk"),
            dir + "/cut.vtk: cannot read the file: Error reading binary data!");
}

TEST(MeshIoBadInput, NoTriangles) {
  const std::string p = bad_dir() + "/none.stl";
  write_text(p, "solid none\nendsolid none\n");
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": the surface is empty (no triangles)");
}

TEST(MeshIoBadInput, NanCoordinatePly) {
  const std::string p = bad_dir() + "/nan.ply";
  write_text(p,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_error<InvalidInput>(p),
            p + ": vertex 1 has a non-finite coordinate (1.000000, nan, 0.000000)");
}

TEST(MeshIoBadInput, NanCoordinateVtp) {
  TriMesh bad = make_tetrahedron();
  bad.points[2].y() = std::nan("");
  auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  w->SetInputData(to_vtk(bad));
  const std::string p = bad_dir() + "/nan.vtp";
  w->SetFileName(p.c_str());
  ASSERT_EQ(w->Write(), 1);
  const Vec3 q = bad.points[2];
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": vertex 2 has a non-finite coordinate (" +
                                             std::to_string(q.x()) + ", nan, " +
                                             std::to_string(q.z()) + ")");
}

TEST(MeshIoBadInput, VertexIndexOutOfRange) {
  const std::string p = bad_dir() + "/index.ply";
  write_text(p,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_EQ(read_error<IoError>(p), p + ": PLY face 0 refers to vertex 7 but there are 3 vertices");
}

TEST(MeshIoBadInput, TruncatedBinaryPly) {
  const std::string dir = bad_dir();
  write_cut_file(labelled_sphere(), dir, "ply", [](size_t n) { return n / 2; });
  EXPECT_EQ(read_error<IoError>(dir + "/cut.ply"),
            dir + "/cut.ply: PLY data ends early or holds an unreadable value");
}

TEST(MeshIoBadInput, LegacyVtkThatIsNotPolydata) {
  const std::string p = bad_dir() + "/grid.vtk";
  write_text(
      p, "# vtk DataFile Version 3.0\ngrid\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\n");
  EXPECT_EQ(read_error<IoError>(p), p + ": not a legacy VTK file holding POLYDATA");
}

// Found by fuzzing (tests/fuzz/) or review: each was undefined behaviour (a double out of
// range converted to int), a hang or a wild read before the fix in surface/.
std::string ply_header(const std::string& face_props) {
  return "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\n" +
         face_props + "end_header\n0 0 0\n1 0 0\n0 1 0\n";
}

TEST(MeshIoBadInput, PlyListCountThatIsNotANumber) {
  const std::string p = bad_dir() + "/count_nan.ply";
  write_text(p, ply_header("property list uchar int vertex_indices\n") + "nan 0 1 2\n");
  EXPECT_EQ(read_error<IoError>(p),
            p + ": PLY integer value \"nan\" is not a whole number within int32");
}

TEST(MeshIoBadInput, PlyVertexIndexTooLargeForInt32) {
  const std::string p = bad_dir() + "/index_huge.ply";
  write_text(p, ply_header("property list uchar int vertex_indices\n") + "3 0 1 1e20\n");
  EXPECT_EQ(read_error<IoError>(p),
            p + ": PLY integer value \"1e20\" is not a whole number within int32");
}

TEST(MeshIoBadInput, PlyLabelThatIsNotWhole) {
  const std::string p = bad_dir() + "/label.ply";
  write_text(p, ply_header("property list uchar int vertex_indices\nproperty int CellEntityIds\n") +
                    "3 0 1 2 2.5\n");
  EXPECT_EQ(read_error<IoError>(p),
            p + ": PLY integer value \"2.5\" is not a whole number within int32");
}

TEST(MeshIoBadInput, PlyElementWithoutPropertiesAndAHugeCountReadsNothing) {
  // Before the fix: 10^18 iterations of an empty loop (a hang).
  const std::string p = bad_dir() + "/empty_element.ply";
  write_text(
      p,
      "ply\nformat ascii 1.0\nelement junk 1000000000000000000\nelement vertex 3\nproperty float "
      "x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_surface(p).num_triangles(), 1);
}

TEST(MeshIoBadInput, LegacyVtkPolygonWithPointOutOfRange) {
  // A quad goes through vtkTriangleFilter, which looked the point up before any check.
  const std::string p = bad_dir() + "/quad_index.vtk";
  write_text(
      p,
      "# vtk DataFile Version 3.0\nq\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n"
      "POLYGONS 1 5\n4 0 1 2 99999999\n");
  EXPECT_EQ(read_error<InvalidInput>(p),
            p + ": cell 0 refers to point 99999999 but there are 3 points");
}

TEST(MeshIoBadInput, LegacyVtkTriangleWithNegativePoint) {
  const std::string p = bad_dir() + "/tri_negative.vtk";
  write_text(
      p,
      "# vtk DataFile Version 3.0\nq\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 0 0 0 1 0\n"
      "POLYGONS 1 4\n3 0 -1 2\n");
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": cell 0 refers to point -1 but there are 3 points");
}

TEST(MeshIo, WriteErrorsAndAtomicity) {
  const std::string dir = test::tmp_dir("io_write");
  const TriMesh m = labelled_sphere();
  expect_error_naming<IoError>([&] { write_surface(m, dir + "/x.xyz"); }, dir + "/x.xyz", "ext");
  { std::ofstream(dir + "/plain-file") << "x"; }  // a folder cannot be made through a file
  const std::string nodir = dir + "/plain-file/x.vtp";
  expect_error_naming<IoError>([&] { write_surface(m, nodir); }, nodir, "folder");
  TriMesh empty;
  expect_error_naming<InvalidInput>([&] { write_surface(empty, dir + "/e.vtp"); }, dir + "/e.vtp",
                                    "empty");
  EXPECT_FALSE(fs::exists(dir + "/e.vtp"));
  // Overwriting an existing file works and leaves no temporary file behind.
  write_surface(make_tetrahedron(), dir + "/over.vtp");
  write_surface(m, dir + "/over.vtp");
  EXPECT_EQ(read_surface(dir + "/over.vtp").num_triangles(), m.num_triangles());
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(MeshIo, MergeCoincidentPoints) {
  // Two triangles sharing an edge, written with separate corners, plus a degenerate one.
  TriMesh soup;
  soup.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0),
                 Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(5, 5, 5)};
  soup.triangles = {{0, 1, 2}, {3, 4, 5}, {0, 3, 1}};
  soup.face_labels = {1, 2, 3};
  const TriMesh m = merge_coincident_points(soup);
  EXPECT_EQ(m.num_vertices(), 4);   // unused (5,5,5) dropped, duplicates merged
  ASSERT_EQ(m.num_triangles(), 2);  // {0, 1, 1} degenerate after merging
  EXPECT_EQ(m.triangles[0], (Tri{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Tri{1, 3, 2}));
  EXPECT_EQ(m.face_labels, (std::vector<int32_t>{1, 2}));
}

// The merge as it was before the hash: sort by coordinates, first index as representative.
TriMesh sorted_merge_reference(const TriMesh& mesh) {
  const int32_t nv = mesh.num_vertices();
  std::vector<int32_t> order(nv), rep(nv);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    const Vec3 &p = mesh.points[a], &q = mesh.points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  });
  for (int32_t i = 0; i < nv;) {
    int32_t j = i;
    while (j < nv && mesh.points[order[j]] == mesh.points[order[i]]) rep[order[j++]] = order[i];
    i = j;
  }
  TriMesh out;
  std::vector<int32_t> index(nv, -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    Tri f = mesh.triangles[t];
    for (int32_t& v : f) v = rep[v];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    out.triangles.push_back(f);
    if (mesh.has_labels()) out.face_labels.push_back(mesh.face_labels[t]);
  }
  for (const Tri& f : out.triangles)
    for (int32_t v : f) index[v] = 0;
  for (int32_t v = 0; v < nv; ++v)
    if (index[v] == 0) {
      index[v] = static_cast<int32_t>(out.points.size());
      out.points.push_back(mesh.points[v]);
    }
  for (Tri& f : out.triangles)
    for (int32_t& v : f) v = index[v];
  return out;
}

TEST(MeshIo, HashMergeEqualsTheSortedMergeExactly) {
  // 20,000 corners drawn from 3,000 grid points (many repeats, -0.0 beside 0.0, unused
  // points, triangles that become degenerate), labelled.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, 2999), coord(-7, 7);
  std::vector<Vec3> grid(3000);
  for (Vec3& p : grid)
    p = Vec3(0.25 * coord(rng), 0.5 * coord(rng), coord(rng) == 0 ? -0.0 : 0.125 * coord(rng));
  TriMesh soup;
  for (int i = 0; i < 20000; ++i) {
    Vec3 p = grid[pick(rng)];
    if (p.x() == 0.0 && i % 2) p.x() = -0.0;
    soup.points.push_back(p);
  }
  std::uniform_int_distribution<int> corner(0, 19999);
  for (int t = 0; t < 6000; ++t) {
    soup.triangles.push_back({corner(rng), corner(rng), corner(rng)});
    soup.face_labels.push_back(t % 9);
  }
  const TriMesh ref = sorted_merge_reference(soup);
  const TriMesh got = merge_coincident_points(soup);
  ASSERT_LT(ref.num_vertices(), 3000);  // the test merges for real
  ASSERT_LT(ref.num_triangles(), 6000);
  EXPECT_EQ(got.points, ref.points);
  EXPECT_EQ(got.triangles, ref.triangles);
  EXPECT_EQ(got.face_labels, ref.face_labels);
  // -0.0 and 0.0 are one point.
  TriMesh signs;
  signs.points = {Vec3(0.0, 1, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(-0.0, 1, 0)};
  signs.triangles = {{0, 1, 2}, {3, 2, 1}};
  const TriMesh merged = merge_coincident_points(signs);
  EXPECT_EQ(merged.num_vertices(), 3);
  EXPECT_EQ(merged.triangles[1], (Tri{0, 2, 1}));
  // A surface whose points are already shared comes back exactly as it is.
  const TriMesh sphere = labelled_sphere();
  const TriMesh same = merge_coincident_points(sphere);
  EXPECT_EQ(same.points, sphere.points);
  EXPECT_EQ(same.triangles, sphere.triangles);
  EXPECT_EQ(same.face_labels, sphere.face_labels);
}

TEST(MeshIo, VtpIsAppendedRawBinaryAndReadBackExactly) {
  const std::string dir = test::tmp_dir("io");
  const std::string path = dir + "/raw.vtp";
  const TriMesh ref = labelled_sphere();
  write_surface(ref, path);
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  EXPECT_EQ(head.find("compressor="), std::string::npos) << head.substr(0, 300);
  EXPECT_NE(head.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_NE(head.find("<DataArray type=\"Int32\" Name=\"connectivity\""), std::string::npos);
  EXPECT_EQ(head.find("encoding=\"base64\""), std::string::npos);
  // VTK alone (as ParaView and VMTK read it): same points, triangles and labels.
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  vtkPolyData* poly = r->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), ref.num_vertices());
  ASSERT_EQ(poly->GetNumberOfPolys(), ref.num_triangles());
  for (int32_t v = 0; v < ref.num_vertices(); ++v) {
    double p[3];
    poly->GetPoint(v, p);
    ASSERT_EQ(Vec3(p[0], p[1], p[2]), ref.points[v]) << v;
  }
  vtkDataArray* ids = poly->GetCellData()->GetArray("CellEntityIds");
  ASSERT_NE(ids, nullptr);
  auto cell = vtkSmartPointer<vtkIdList>::New();
  for (int32_t t = 0; t < ref.num_triangles(); ++t) {
    poly->GetPolys()->GetCellAtId(t, cell);
    ASSERT_EQ(cell->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(cell->GetId(k), ref.triangles[t][k]) << t;
    ASSERT_EQ(ids->GetTuple1(t), ref.face_labels[t]) << t;
  }
  // read_surface: the same arrays, in the same order (nothing to merge).
  const TriMesh got = read_surface(path);
  EXPECT_EQ(got.points, ref.points);
  EXPECT_EQ(got.triangles, ref.triangles);
  EXPECT_EQ(got.face_labels, ref.face_labels);
}

// A VTP of triangles with a vertex cell first (cell data covers it) and labels as doubles.
std::string write_triangles_vtp(const std::string& path, const std::vector<double>& labels,
                                const std::vector<vtkIdType>& corners) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  for (const Vec3& p : make_tetrahedron().points) pts->InsertNextPoint(p.x(), p.y(), p.z());
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  for (size_t i = 0; i + 2 < corners.size(); i += 3) polys->InsertNextCell(3, &corners[i]);
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType v0 = 0;
  verts->InsertNextCell(1, &v0);
  poly->SetPoints(pts);
  poly->SetVerts(verts);
  poly->SetPolys(polys);
  auto ids = vtkSmartPointer<vtkDoubleArray>::New();
  ids->SetName("CellEntityIds");
  for (double l : labels) ids->InsertNextValue(l);
  poly->GetCellData()->AddArray(ids);
  auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  w->SetInputData(poly);
  w->SetFileName(path.c_str());
  EXPECT_EQ(w->Write(), 1);
  return path;
}

TEST(MeshIo, TrianglesWithAVertexCellFirstKeepTheirLabels) {
  std::vector<vtkIdType> corners;
  for (const Tri& t : make_tetrahedron().triangles)
    corners.insert(corners.end(), t.begin(), t.end());
  const std::string p =
      write_triangles_vtp(test::tmp_dir("io") + "/verts_first.vtp", {99, 5, 6, 7, 8}, corners);
  const TriMesh m = read_surface(p);
  EXPECT_EQ(m.triangles, make_tetrahedron().triangles);
  EXPECT_EQ(m.face_labels, (std::vector<int32_t>{5, 6, 7, 8}));
}

TEST(MeshIoBadInput, VtpTriangleLabelThatIsNotWhole) {
  std::vector<vtkIdType> corners;
  for (const Tri& t : make_tetrahedron().triangles)
    corners.insert(corners.end(), t.begin(), t.end());
  const std::string p =
      write_triangles_vtp(bad_dir() + "/half_label.vtp", {99, 5, 6.5, 7, 8}, corners);
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": cell array CellEntityIds value " +
                                             std::to_string(6.5) +
                                             " of cell 2 is not an Int32 integer");
}

TEST(MeshIoBadInput, VtpTriangleWithPointOutOfRange) {
  const std::string p =
      write_triangles_vtp(bad_dir() + "/point_range.vtp", {99, 5, 6}, {0, 1, 2, 0, 2, 9});
  EXPECT_EQ(read_error<InvalidInput>(p), p + ": cell 2 refers to point 9 but there are 4 points");
}

TEST(MeshIo, StlHashMergeEqualsVtksMergingReader) {
  // A degenerate facet first (its lone corner becomes an unused point), then a sphere's
  // facets with their corners repeated, as ASCII STL.
  std::ostringstream stl;
  stl.precision(9);
  stl << "solid s\n facet normal 0 0 0\n  outer loop\n   vertex 9 9 9\n   vertex 1 0 0\n   vertex "
         "1 0 0\n"
         "  endloop\n endfacet\n";
  const TriMesh sphere = make_icosphere(2.0, 2, Vec3(0.5, 0, -1));
  for (const Tri& t : sphere.triangles) {
    stl << " facet normal 0 0 0\n  outer loop\n";
    for (int32_t v : t) {
      const Eigen::Vector3f p = sphere.points[v].cast<float>();
      stl << "   vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    stl << "  endloop\n endfacet\n";
  }
  stl << "endsolid s\n";
  const std::string path = test::tmp_dir("io") + "/soup.stl";
  write_text(path, stl.str());
  auto r = vtkSmartPointer<vtkSTLReader>::New();
  r->MergingOn();
  r->SetFileName(path.c_str());
  r->Update();
  const TriMesh ref = merge_coincident_points(from_vtk(r->GetOutput(), "vtk"));
  const TriMesh got = read_surface(path);
  ASSERT_EQ(got.num_triangles(), sphere.num_triangles());
  EXPECT_EQ(got.num_vertices(), sphere.num_vertices());
  EXPECT_EQ(got.points, ref.points);
  EXPECT_EQ(got.triangles, ref.triangles);
}

}  // namespace
}  // namespace arbor
