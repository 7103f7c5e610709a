#include "checks/self_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <sstream>
#include <utility>

#include "core/errors.h"
#include "core/format.h"
#include "core/geometry.h"

namespace arbor {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

using Kernel = K;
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

// A set of distinct 64-bit keys: open addressing with linear probing, built once.
class CellSet {
 public:
  explicit CellSet(const std::vector<int64_t>& keys) {
    size_t cap = 16;
    while (cap < 2 * keys.size()) cap *= 2;
    mask_ = cap - 1;
    key_.assign(cap, 0);
    used_.assign(cap, 0);
    for (int64_t k : keys) {
      size_t i = hash(k);
      while (used_[i] && key_[i] != k) i = (i + 1) & mask_;
      key_[i] = k;
      used_[i] = 1;
    }
  }
  bool contains(int64_t k) const {
    for (size_t i = hash(k); used_[i]; i = (i + 1) & mask_)
      if (key_[i] == k) return true;
    return false;
  }

 private:
  size_t hash(int64_t k) const {
    return static_cast<size_t>((static_cast<uint64_t>(k) * 0x9E3779B97F4A7C15ULL) >> 17) & mask_;
  }
  std::vector<int64_t> key_;
  std::vector<char> used_;
  size_t mask_ = 0;
};

// Builds a Surface_mesh of the triangles `faces` (all when empty); face i of the result is
// faces[i]. Returns false when a face cannot be added (non-manifold subset).
bool build_sm(const TriMesh& mesh, const std::vector<int32_t>& faces, SM& sm, int32_t* bad) {
  std::vector<int32_t> vmap(mesh.points.size(), -1);
  auto add_vertex = [&](int32_t v) {
    if (vmap[v] < 0) {
      const Vec3& p = mesh.points[v];
      vmap[v] = static_cast<int32_t>(sm.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
    }
    return SM::Vertex_index(vmap[v]);
  };
  const size_t n = faces.empty() ? mesh.triangles.size() : faces.size();
  for (size_t i = 0; i < n; ++i) {
    const int32_t t = faces.empty() ? static_cast<int32_t>(i) : faces[i];
    const Tri& f = mesh.triangles[t];
    const SM::Vertex_index a = add_vertex(f[0]), b = add_vertex(f[1]), c = add_vertex(f[2]);
    if (sm.add_face(a, b, c) == SM::null_face()) {
      *bad = t;
      return false;
    }
  }
  return true;
}

// "what: triangle t at (x, y, z) cannot be added to a manifold surface" (its centroid).
std::string not_manifold_at(const TriMesh& mesh, int32_t t, const std::string& what) {
  const Tri& f = mesh.triangles[t];
  const Vec3 c = (mesh.points[f[0]] + mesh.points[f[1]] + mesh.points[f[2]]) / 3.0;
  return what + ": triangle " + std::to_string(t) + " at " + format_point(c) +
         " cannot be added to a manifold surface";
}

// Runs CGAL on the faces (all when empty): every intersecting pair in original indices,
// each as (min, max), sorted and without repeats.
std::vector<TrianglePair> collect_pairs(const TriMesh& mesh, const std::vector<int32_t>& faces,
                                        const std::string& what) {
  SM sm;
  int32_t bad = -1;
  std::vector<std::pair<SM::Face_index, SM::Face_index>> pairs;
  std::vector<int32_t> index;  // sm face -> original triangle
  if (build_sm(mesh, faces, sm, &bad)) {
    PMP::self_intersections(sm, std::back_inserter(pairs));
    index = faces;
  } else {
    if (faces.empty()) throw InvalidInput(not_manifold_at(mesh, bad, what));
    // A non-manifold subset: check the selected faces inside the whole surface.
    SM whole;
    if (!build_sm(mesh, {}, whole, &bad)) throw InvalidInput(not_manifold_at(mesh, bad, what));
    std::vector<SM::Face_index> range;
    for (int32_t t : faces) range.push_back(SM::Face_index(t));
    PMP::self_intersections(range, whole, std::back_inserter(pairs));
  }
  std::vector<TrianglePair> out;
  out.reserve(pairs.size());
  for (const auto& [f, g] : pairs) {
    int32_t a = static_cast<int32_t>(f), b = static_cast<int32_t>(g);
    if (!index.empty()) a = index[a], b = index[b];
    out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

SelfIntersection first_pair(const TriMesh& mesh, const std::vector<TrianglePair>& pairs) {
  SelfIntersection r;
  if (pairs.empty()) return r;
  r.found = true;
  r.triangle_a = pairs.front().first;
  r.triangle_b = pairs.front().second;
  r.where = r.triangle_a == r.triangle_b ? centroid(mesh, r.triangle_a)
                                         : intersection_point(mesh, r.triangle_a, r.triangle_b);
  return r;
}

// The focus triangles and every triangle whose bounding box meets a grid cell that a
// focus triangle's box meets, in index order.
std::vector<int32_t> select_near(const TriMesh& mesh, const std::vector<char>& focus,
                                 const std::string& what);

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

std::string describe_self_intersection(const SelfIntersection& s, const std::string& what) {
  std::ostringstream os;
  os.precision(6);
  if (s.triangle_a == s.triangle_b)
    os << what << ": triangle " << s.triangle_a << " is degenerate (zero area) at (" << s.where.x()
       << ", " << s.where.y() << ", " << s.where.z() << ")";
  else
    os << what << ": input surface self-intersects near (" << s.where.x() << ", " << s.where.y()
       << ", " << s.where.z() << ") (triangles " << s.triangle_a << " and " << s.triangle_b << ")";
  return os.str();
}

void require_no_self_intersection(const TriMesh& mesh, const std::string& what) {
  validate_mesh(mesh, what);
  const SelfIntersection s = find_self_intersection(mesh);
  if (s.found) throw InvalidInput(describe_self_intersection(s, what));
}

void require_no_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                       const std::string& what) {
  validate_mesh(mesh, what);
  const SelfIntersection s = find_self_intersection_near(mesh, focus, what);
  if (s.found) throw InvalidInput(describe_self_intersection(s, what));
}

namespace {

std::vector<int32_t> select_near(const TriMesh& mesh, const std::vector<char>& focus,
                                 const std::string& what) {
  if (focus.size() != mesh.triangles.size())
    throw InvalidInput(what + ": focus has " + std::to_string(focus.size()) + " entries for " +
                       std::to_string(mesh.triangles.size()) + " triangles");
  auto tbox = [&](int32_t t, Vec3& lo, Vec3& hi) {
    const Tri& f = mesh.triangles[t];
    lo = mesh.points[f[0]].cwiseMin(mesh.points[f[1]]).cwiseMin(mesh.points[f[2]]);
    hi = mesh.points[f[0]].cwiseMax(mesh.points[f[1]]).cwiseMax(mesh.points[f[2]]);
  };
  // Occupied cells of a grid sized to the focus triangles, in a hash set.
  double sum = 0.0;
  int64_t nf = 0;
  BoundingBox all = bounding_box(mesh);
  for (int32_t t = 0; t < mesh.num_triangles(); ++t)
    if (focus[t]) {
      Vec3 lo, hi;
      tbox(t, lo, hi);
      sum += (hi - lo).maxCoeff();
      ++nf;
    }
  if (nf == 0) return {};
  const double cell = std::max(sum / nf, 1e-9 * all.diagonal());
  auto cell_index = [&](double x, double o) {
    return static_cast<int64_t>(std::floor((x - o) / cell));
  };
  // Shifted as unsigned: a cell index may be negative (−1 just outside the box).
  auto key = [](int64_t i, int64_t j, int64_t k) {
    return static_cast<int64_t>((static_cast<uint64_t>(i) << 42) ^
                                (static_cast<uint64_t>(j) << 21) ^ static_cast<uint64_t>(k));
  };
  const double eps = 1e-9 * all.diagonal();
  std::vector<int64_t> cells;
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
    if (!focus[t]) continue;
    Vec3 lo, hi;
    tbox(t, lo, hi);
    for (int64_t k = cell_index(lo.z() - eps, all.min.z());
         k <= cell_index(hi.z() + eps, all.min.z()); ++k)
      for (int64_t j = cell_index(lo.y() - eps, all.min.y());
           j <= cell_index(hi.y() + eps, all.min.y()); ++j)
        for (int64_t i = cell_index(lo.x() - eps, all.min.x());
             i <= cell_index(hi.x() + eps, all.min.x()); ++i)
          cells.push_back(key(i, j, k));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  const CellSet occupied(cells);
  // The cell of every vertex (a triangle's cell range is that of its vertices: floor is
  // monotonic), then the triangles whose box meets an occupied cell, in parallel.
  const int32_t nv = mesh.num_vertices(), nt = mesh.num_triangles();
  std::vector<std::array<int64_t, 3>> vcell(nv);
#pragma omp parallel for schedule(static)
  for (int32_t v = 0; v < nv; ++v)
    for (int a = 0; a < 3; ++a) vcell[v][a] = cell_index(mesh.points[v][a], all.min[a]);
  std::vector<char> selected(nt, 0);
#pragma omp parallel for schedule(static)
  for (int32_t t = 0; t < nt; ++t) {
    if (focus[t]) {
      selected[t] = 1;
      continue;
    }
    const Tri& f = mesh.triangles[t];
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min({vcell[f[0]][a], vcell[f[1]][a], vcell[f[2]][a]});
      hi[a] = std::max({vcell[f[0]][a], vcell[f[1]][a], vcell[f[2]][a]});
    }
    bool hit =
        (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1) > 64;  // long: keep it
    for (int64_t k = lo[2]; k <= hi[2] && !hit; ++k)
      for (int64_t j = lo[1]; j <= hi[1] && !hit; ++j)
        for (int64_t i = lo[0]; i <= hi[0] && !hit; ++i) hit = occupied.contains(key(i, j, k));
    selected[t] = hit;
  }
  std::vector<int32_t> faces;
  for (int32_t t = 0; t < nt; ++t)
    if (selected[t]) faces.push_back(t);
  return faces;
}

}  // namespace

SelfIntersection find_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                             const std::string& what) {
  return first_pair(mesh, find_self_intersections_near(mesh, focus, what));
}

std::vector<TrianglePair> find_self_intersections(const TriMesh& mesh, const std::string& what) {
  return collect_pairs(mesh, {}, what);
}

std::vector<TrianglePair> find_self_intersections_near(const TriMesh& mesh,
                                                       const std::vector<char>& focus,
                                                       const std::string& what) {
  const std::vector<int32_t> faces = select_near(mesh, focus, what);
  if (faces.empty()) return {};
  return collect_pairs(mesh, faces, what);
}

}  // namespace arbor
