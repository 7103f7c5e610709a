#include "volume/self_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/intersections.h>

#include <iterator>
#include <sstream>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace arbor {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Face = Mesh::Face_index;

Point to_cgal(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }

Kernel::Triangle_3 triangle(const TriMesh& m, int32_t t) {
  const Tri& f = m.triangles[t];
  return Kernel::Triangle_3(to_cgal(m.points[f[0]]), to_cgal(m.points[f[1]]),
                            to_cgal(m.points[f[2]]));
}

Vec3 centroid(const TriMesh& m, int32_t t) {
  const Tri& f = m.triangles[t];
  return (m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0;
}

// A representative point of the intersection of two triangles known to intersect; the
// midpoint of their centroids if the construction yields nothing (rounding).
Vec3 intersection_point(const TriMesh& m, int32_t a, int32_t b) {
  const auto result = CGAL::intersection(triangle(m, a), triangle(m, b));
  Vec3 sum = Vec3::Zero();
  int n = 0;
  auto add = [&](const Point& p) {
    sum += Vec3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    ++n;
  };
  if (result) {
    if (const Point* p = boost::get<Point>(&*result)) {
      add(*p);
    } else if (const auto* s = boost::get<Kernel::Segment_3>(&*result)) {
      add(s->source()), add(s->target());
    } else if (const auto* t = boost::get<Kernel::Triangle_3>(&*result)) {
      for (int i = 0; i < 3; ++i) add(t->vertex(i));
    } else if (const auto* v = boost::get<std::vector<Point>>(&*result)) {
      for (const Point& p : *v) add(p);
    }
  }
  if (n == 0) return 0.5 * (centroid(m, a) + centroid(m, b));
  return sum / n;
}

}  // namespace

SelfIntersection find_self_intersection(const TriMesh& mesh) {
  Mesh sm;
  sm.reserve(static_cast<Mesh::size_type>(mesh.points.size()),
             static_cast<Mesh::size_type>(3 * mesh.triangles.size() / 2),
             static_cast<Mesh::size_type>(mesh.triangles.size()));
  for (const Vec3& p : mesh.points) sm.add_vertex(to_cgal(p));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Tri& f = mesh.triangles[t];
    const Face face =
        sm.add_face(Mesh::Vertex_index(f[0]), Mesh::Vertex_index(f[1]), Mesh::Vertex_index(f[2]));
    // Faces are numbered in insertion order, so face index == triangle index; a refused
    // face (non-manifold input) would break that, and the precondition excludes it.
    if (face == Mesh::null_face() || static_cast<size_t>(face.idx()) != t)
      throw StageError("self-intersection test: triangle " + std::to_string(t) +
                       " could not be added to the half-edge mesh (non-manifold input)");
  }
  std::vector<std::pair<Face, Face>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs),
                                                    CGAL::parameters::maximum_number(1));
  SelfIntersection r;
  if (pairs.empty()) return r;
  r.found = true;
  r.triangle_a = static_cast<int32_t>(std::min(pairs[0].first.idx(), pairs[0].second.idx()));
  r.triangle_b = static_cast<int32_t>(std::max(pairs[0].first.idx(), pairs[0].second.idx()));
  r.where = r.triangle_a == r.triangle_b ? centroid(mesh, r.triangle_a)
                                         : intersection_point(mesh, r.triangle_a, r.triangle_b);
  return r;
}

void require_no_self_intersection(const TriMesh& mesh, const std::string& what) {
  const SelfIntersection s = find_self_intersection(mesh);
  if (!s.found) return;
  std::ostringstream os;
  os.precision(6);
  if (s.triangle_a == s.triangle_b) {
    os << what << ": triangle " << s.triangle_a << " is degenerate (zero area) at (" << s.where.x()
       << ", " << s.where.y() << ", " << s.where.z() << ")";
  } else {
    os << what << ": input surface self-intersects near (" << s.where.x() << ", " << s.where.y()
       << ", " << s.where.z() << ") (triangles " << s.triangle_a << " and " << s.triangle_b << ")";
  }
  throw InvalidInput(os.str());
}

}  // namespace arbor
