#include "checks/self_intersection.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "fixtures.h"

namespace arbor {
namespace {

TEST(SelfIntersection, CleanSurfacesPass) {
  EXPECT_FALSE(find_self_intersection(test::make_capped_cylinder(1, 2, 16, 4)).found);
  EXPECT_FALSE(find_self_intersection(test::make_labelled_box(1, 2, 3, 2, 3, 4)).found);
  EXPECT_FALSE(find_self_intersection(make_icosphere(1.0, 3)).found);
  // Two disjoint boxes are fine.
  EXPECT_FALSE(find_self_intersection(
                   test::merge(test::make_labelled_box(1, 1, 1, 2, 2, 2),
                               test::make_labelled_box(1, 1, 1, 2, 2, 2, Vec3(1.5, 0, 0))))
                   .found);
}

TEST(SelfIntersection, PokedVertexIsFound) {
  // Push one vertex of a sphere through the opposite side.
  TriMesh s = make_icosphere(1.0, 2);
  int32_t top = 0;
  for (int32_t v = 0; v < s.num_vertices(); ++v)
    if (s.points[v].z() > s.points[top].z()) top = v;
  s.points[top] = Vec3(0, 0, -1.5);
  const SelfIntersection r = find_self_intersection(s);
  ASSERT_TRUE(r.found);
  EXPECT_NE(r.triangle_a, r.triangle_b);
  EXPECT_LE(r.where.norm(), 1.0 + 1e-9);  // the crossing is on the sphere (or inside)
  EXPECT_LT(r.where.z(), -0.5);
}

// Three triangles on one edge are not a manifold surface: the crossing test refuses it,
// naming the triangle it could not add and where it lies (the outlet step fails the cut
// nearest that point instead of ending the run).
TEST(SelfIntersection, NonManifoldEdgeNamesTheTriangleAndItsPosition) {
  TriMesh m;
  m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 3)};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  try {
    find_self_intersections(m, "fan");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "fan: triangle 2 at (0.333333, 0, 1) cannot be added to a "
                 "manifold surface");
  }
}

TEST(SelfIntersection, DegenerateTriangleIsReported) {
  TriMesh s = test::make_labelled_box(1, 1, 1, 2, 2, 2);
  // Collapse a vertex of one triangle onto the midpoint of its opposite edge's line:
  // flatten the top face centre vertex into its neighbours' line keeps a closed mesh.
  const Tri t = s.triangles[0];
  s.points[t[0]] = 0.5 * (s.points[t[1]] + s.points[t[2]]);
  try {
    require_no_self_intersection(s, "test");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(msg.find("degenerate") != std::string::npos ||
                msg.find("self-intersects") != std::string::npos)
        << msg;
  }
}

}  // namespace
}  // namespace arbor
