#include "core/topology.h"

#include <gtest/gtest.h>

#include "core/boundary_loops.h"
#include "core/components.h"
#include "core/errors.h"
#include "core/orientation.h"
#include "core/shapes.h"

using namespace arbor;

TEST(Topology, TetrahedronIsClosedWithEulerTwo) {
  const TriMesh m = make_tetrahedron();
  const Topology t = build_topology(m);
  EXPECT_TRUE(is_closed(t));
  EXPECT_EQ(euler_characteristic(m, t), 2);
  EXPECT_TRUE(boundary_loops(m, t).empty());
  for (int32_t h = 0; h < 12; ++h) {
    ASSERT_GE(t.opposite[h], 0);
    EXPECT_EQ(t.opposite[t.opposite[h]], h);
    EXPECT_EQ(he_origin(m, t.opposite[h]), he_target(m, h));
  }
}

TEST(Topology, OpenTubeHasTwoLoopsAndEulerZero) {
  const TriMesh m = make_open_cylinder(1.0, 3.0, 16, 6);
  const Topology t = build_topology(m);
  EXPECT_FALSE(is_closed(t));
  EXPECT_EQ(count_border_edges(t), 32);
  EXPECT_EQ(euler_characteristic(m, t), 0);
  const auto loops = boundary_loops(m, t);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].size(), 16u);
  EXPECT_EQ(loops[1].size(), 16u);
  // Every vertex fan is complete: a rotation from vertex_out reaches all its triangles.
  std::vector<int> valence(m.points.size(), 0), reached(m.points.size(), 0);
  for (const Tri& f : m.triangles)
    for (int32_t v : f) ++valence[v];
  for (int32_t v = 0; v < m.num_vertices(); ++v)
    for_each_outgoing(m, t, v, [&](int32_t h) {
      EXPECT_EQ(he_origin(m, h), v);
      ++reached[v];
    });
  EXPECT_EQ(valence, reached);
}

TEST(Topology, SphereAndTorusEuler) {
  const TriMesh s = make_icosphere(1.0, 3);
  EXPECT_EQ(euler_characteristic(s, build_topology(s)), 2);
  const TriMesh tor = make_torus(3.0, 1.0, 24, 12);
  EXPECT_EQ(euler_characteristic(tor, build_topology(tor)), 0);
  const TriMesh c = make_capsule(1.0, 4.0, 24);
  const Topology ct = build_topology(c);
  EXPECT_TRUE(is_closed(ct));
  EXPECT_EQ(euler_characteristic(c, ct), 2);
}

TEST(Topology, NonManifoldEdgeNamesTheVertex) {
  TriMesh m = make_tetrahedron();
  m.points.push_back(Vec3(2, 2, 2));
  m.triangles.push_back({0, 1, 4});  // a third triangle on edge (0, 1)
  try {
    build_topology(m);
    FAIL() << "no error";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("non-manifold edge"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vertex 0"), std::string::npos) << e.what();
  }
}

TEST(Topology, BowTieVertexNamesTheVertex) {
  TriMesh m;
  m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, -1, 0)};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};  // two fans meeting only at vertex 0
  try {
    build_topology(m);
    FAIL() << "no error";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("bow-tie vertex 0 at (0, 0, 0)"), std::string::npos)
        << e.what();
  }
}

TEST(Topology, InconsistentOrientationIsAnError) {
  TriMesh m = make_tetrahedron();
  std::swap(m.triangles[0][1], m.triangles[0][2]);
  EXPECT_THROW(build_topology(m), TopologyError);
}

// An icosphere of radius 1 (level 2: 320 triangles, 162 vertices) and one of radius 0.5
// (level 1: 80 triangles) centred at (5, 0, 0), in one mesh.
namespace {
TriMesh two_spheres() {
  TriMesh a = make_icosphere(1.0, 2);
  const TriMesh b = make_icosphere(0.5, 1, Vec3(5, 0, 0));
  const int32_t off = a.num_vertices();
  for (const Vec3& p : b.points) a.points.push_back(p);
  for (const Tri& f : b.triangles) a.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  return a;
}
}  // namespace

TEST(Components, CountsAndKeepsLargest) {
  const TriMesh a = two_spheres();
  const Topology t = build_topology(a);
  EXPECT_EQ(connected_components(a, t).count, 2);
  std::vector<ComponentSize> left_out;
  const TriMesh big = keep_largest_component(a, t, &left_out);
  EXPECT_EQ(big.num_triangles(), 320);
  EXPECT_EQ(big.num_vertices(), 162);
  ASSERT_EQ(left_out.size(), 1u);  // the small sphere
  EXPECT_EQ(left_out[0].triangles, 80);
  EXPECT_LT((left_out[0].centroid - Vec3(5, 0, 0)).norm(), 1e-12);
}

// Sizes per component: triangles, area near the sphere's 4 pi r^2 (an icosphere's flat
// triangles lie inside it: level 2 is 1.9 % short, level 1 7.4 %), centroid at the centre.
TEST(Components, SizesGiveTrianglesAreaAndCentroid) {
  const TriMesh a = two_spheres();
  const Components c = connected_components(a, build_topology(a));
  const std::vector<ComponentSize> s = component_sizes(a, c);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].triangles, 320);
  EXPECT_EQ(s[1].triangles, 80);
  const double sphere = 4.0 * M_PI;
  EXPECT_NEAR(s[0].area / sphere, 0.981, 0.005);
  EXPECT_NEAR(s[1].area / (0.25 * sphere), 0.926, 0.005);
  EXPECT_LT(s[0].centroid.norm(), 1e-12);
  EXPECT_LT((s[1].centroid - Vec3(5, 0, 0)).norm(), 1e-12);
}

TEST(Orientation, DetectsAndFixesInwardSurface) {
  TriMesh m = make_icosphere(2.0, 2);
  Topology t = build_topology(m);
  EXPECT_TRUE(is_outward(m, t));
  for (Tri& f : m.triangles) std::swap(f[1], f[2]);
  t = build_topology(m);
  EXPECT_FALSE(is_outward(m, t));
  EXPECT_EQ(orient_outward(m, t), 1);
  EXPECT_TRUE(is_outward(m, t));
}

#include "core/mesh_check.h"

TEST(MeshCheck, OpenSurfaceNamesABorderVertex) {
  const TriMesh tube = make_open_cylinder(1.0, 2.0, 12, 4);
  try {
    require_closed_manifold(tube, "tube.stl");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(
        std::string(e.what()).find("tube.stl: the surface is open (24 border edges in 2 holes)"),
        std::string::npos)
        << e.what();
  }
  const MeshReport r = check_mesh(make_capsule(1.0, 2.0, 24), "capsule");
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.euler, 2);
}
