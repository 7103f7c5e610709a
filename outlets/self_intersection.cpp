#include "outlets/self_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "core/geometry.h"

namespace arbor {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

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

[[noreturn]] void report(const TriMesh& mesh, int32_t a, int32_t b, const std::string& what) {
  const Tri& f = mesh.triangles[a];
  const Vec3 c = (mesh.points[f[0]] + mesh.points[f[1]] + mesh.points[f[2]]) / 3.0;
  std::ostringstream os;
  os << what << ": triangles " << a << " and " << b << " intersect near (" << c.x() << ", " << c.y()
     << ", " << c.z() << ")";
  throw InvalidInput(os.str());
}

// Runs CGAL on the faces (all when empty) and reports the first pair in original indices.
void check(const TriMesh& mesh, const std::vector<int32_t>& faces, const std::string& what) {
  SM sm;
  int32_t bad = -1;
  std::vector<std::pair<SM::Face_index, SM::Face_index>> pairs;
  std::vector<int32_t> index;  // sm face -> original triangle
  if (build_sm(mesh, faces, sm, &bad)) {
    PMP::self_intersections(sm, std::back_inserter(pairs));
    index = faces;
  } else {
    if (faces.empty())
      throw InvalidInput(what + ": triangle " + std::to_string(bad) +
                         " cannot be added to a manifold surface");
    // A non-manifold subset: check the selected faces inside the whole surface.
    SM whole;
    if (!build_sm(mesh, {}, whole, &bad))
      throw InvalidInput(what + ": triangle " + std::to_string(bad) +
                         " cannot be added to a manifold surface");
    std::vector<SM::Face_index> range;
    for (int32_t t : faces) range.push_back(SM::Face_index(t));
    PMP::self_intersections(range, whole, std::back_inserter(pairs));
  }
  if (pairs.empty()) return;
  std::pair<int32_t, int32_t> first(INT32_MAX, INT32_MAX);
  for (const auto& [f, g] : pairs) {
    int32_t a = static_cast<int32_t>(f), b = static_cast<int32_t>(g);
    if (!index.empty()) a = index[a], b = index[b];
    first = std::min(first, std::make_pair(std::min(a, b), std::max(a, b)));
  }
  report(mesh, first.first, first.second, what);
}

}  // namespace

void require_no_self_intersection(const TriMesh& mesh, const std::string& what) {
  validate_mesh(mesh, what);
  check(mesh, {}, what);
}

void require_no_self_intersection_near(const TriMesh& mesh, const std::vector<char>& focus,
                                       const std::string& what) {
  validate_mesh(mesh, what);
  if (focus.size() != mesh.triangles.size())
    throw InvalidInput(what + ": focus has " + std::to_string(focus.size()) + " entries for " +
                       std::to_string(mesh.triangles.size()) + " triangles");
  auto tbox = [&](int32_t t, Vec3& lo, Vec3& hi) {
    const Tri& f = mesh.triangles[t];
    lo = mesh.points[f[0]].cwiseMin(mesh.points[f[1]]).cwiseMin(mesh.points[f[2]]);
    hi = mesh.points[f[0]].cwiseMax(mesh.points[f[1]]).cwiseMax(mesh.points[f[2]]);
  };
  // Occupied cells of a grid sized to the focus triangles (sorted keys, binary search).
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
  if (nf == 0) return;
  const double cell = std::max(sum / nf, 1e-9 * all.diagonal());
  auto cell_index = [&](double x, double o) {
    return static_cast<int64_t>(std::floor((x - o) / cell));
  };
  auto key = [](int64_t i, int64_t j, int64_t k) { return (i << 42) ^ (j << 21) ^ k; };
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
  std::vector<int32_t> faces;
  for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
    if (focus[t]) {
      faces.push_back(t);
      continue;
    }
    Vec3 lo, hi;
    tbox(t, lo, hi);
    const int64_t i0 = cell_index(lo.x(), all.min.x()), i1 = cell_index(hi.x(), all.min.x());
    const int64_t j0 = cell_index(lo.y(), all.min.y()), j1 = cell_index(hi.y(), all.min.y());
    const int64_t k0 = cell_index(lo.z(), all.min.z()), k1 = cell_index(hi.z(), all.min.z());
    bool hit = (i1 - i0 + 1) * (j1 - j0 + 1) * (k1 - k0 + 1) > 64;  // a long triangle: keep it
    for (int64_t k = k0; k <= k1 && !hit; ++k)
      for (int64_t j = j0; j <= j1 && !hit; ++j)
        for (int64_t i = i0; i <= i1 && !hit; ++i)
          hit = std::binary_search(cells.begin(), cells.end(), key(i, j, k));
    if (hit) faces.push_back(t);
  }
  check(mesh, faces, what);
}

}  // namespace arbor
