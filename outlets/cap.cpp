#include "outlets/cap.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_no_edge_refinement_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/lloyd_optimize_mesh_2.h>

#include <cmath>
#include <sstream>

#include "core/errors.h"
#include "core/format.h"
#include "core/geometry.h"
#include "core/plane_geometry.h"

namespace arbor {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct RimIndex {
  int32_t value = -1;  ///< position in the rim, -1 for refinement points
};
using Vbi = CGAL::Triangulation_vertex_base_with_info_2<RimIndex, K>;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K, Vbi>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Mesher = CGAL::Delaunay_mesher_no_edge_refinement_2<CDT, Criteria>;
using P2 = K::Point_2;

// Triangulates one rim; appends points to `out` and triangles (ccw about n) to `tris`.
void cap_one(const std::vector<Vec3>& pts, const std::vector<int32_t>& rim, const Vec3& c,
             const Vec3& n, const CapParams& p, const std::string& where,
             std::vector<Vec3>& new_points, int32_t first_new_id, std::vector<Tri>& tris) {
  Vec3 e1, e2;
  plane_basis(n, e1, e2);
  const size_t nr = rim.size();
  CDT cdt;
  std::vector<CDT::Vertex_handle> vh(nr);
  double perim = 0.0;
  for (size_t i = 0; i < nr; ++i) {
    const Vec3 x = pts[rim[i]] - c;
    vh[i] = cdt.insert(P2(e1.dot(x), e2.dot(x)));
    if (vh[i]->info().value >= 0)
      throw InvalidInput(where + ": rim vertices " + std::to_string(rim[vh[i]->info().value]) +
                         " and " + std::to_string(rim[i]) + " coincide in the plane at " +
                         format_point(pts[rim[i]]));
    vh[i]->info().value = static_cast<int32_t>(i);
    perim += (pts[rim[i]] - pts[rim[(i + 1) % nr]]).norm();
  }
  for (size_t i = 0; i < nr; ++i) cdt.insert_constraint(vh[i], vh[(i + 1) % nr]);
  if (cdt.number_of_vertices() != nr)
    throw StageError(where +
                     ": the rim is not a simple polygon in its plane (its edges cross near " +
                     format_point(pts[rim[0]]) + ")");
  const double h = p.size_factor * perim / static_cast<double>(nr);
  const double s = std::sin(p.min_angle_deg * M_PI / 180.0);
  // The size bound is on the longest edge; 1.3 h gives a mean interior edge close to h.
  Mesher mesher(cdt, Criteria(s * s, 1.3 * h));
  mesher.clear_seeds();  // CGAL 5.5 reads its seeds flag before setting it otherwise
  mesher.refine_mesh();
  if (p.lloyd_iterations > 0)
    CGAL::lloyd_optimize_mesh_2(cdt, CGAL::parameters::max_iteration_number = p.lloyd_iterations);
  for (size_t i = 0; i < nr; ++i)
    if (!cdt.is_edge(vh[i], vh[(i + 1) % nr]))
      throw StageError(where + ": the refinement split rim edge " + std::to_string(rim[i]) + "–" +
                       std::to_string(rim[(i + 1) % nr]) + " at " + format_point(pts[rim[i]]));
  // New points: numbered in the triangulation's vertex order (deterministic for a given rim).
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    if (v->info().value >= 0) continue;
    v->info().value = -2 - static_cast<int32_t>(new_points.size());
    const P2& q = v->point();
    new_points.push_back(c + q.x() * e1 + q.y() * e2);
  }
  auto id_of = [&](CDT::Vertex_handle v) {
    const int32_t iv = v->info().value;
    return iv >= 0 ? rim[iv] : first_new_id + (-2 - iv);
  };
  size_t count = 0;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    tris.push_back({id_of(f->vertex(0)), id_of(f->vertex(1)), id_of(f->vertex(2))});
    ++count;
  }
  if (count + 2 < nr)
    throw StageError(where + ": the cap has " + std::to_string(count) + " triangles for a rim of " +
                     std::to_string(nr) + " vertices near " + format_point(pts[rim[0]]));
}

}  // namespace

RimCap triangulate_rim(const std::vector<Vec3>& points, const std::vector<int32_t>& rim,
                       const CutPlane& plane, int32_t first_new_id, const CapParams& p,
                       const std::string& where) {
  RimCap out;
  try {
    cap_one(points, rim, plane.point, plane.normal, p, where, out.points, first_new_id,
            out.triangles);
  } catch (const CGAL::Failure_exception& e) {
    throw StageError(where + ": CGAL failed near " + format_point(points[rim[0]]) + ": " +
                     e.what());
  }
  return out;
}

TriMesh cap_rims(const TriMesh& truncated, const std::vector<std::vector<int32_t>>& rims,
                 const std::vector<CutPlane>& planes, const std::vector<int32_t>& cap_labels,
                 const CapParams& p) {
  if (rims.size() != planes.size() || rims.size() != cap_labels.size())
    throw InvalidInput("cap_rims: " + std::to_string(rims.size()) + " rims, " +
                       std::to_string(planes.size()) + " planes and " +
                       std::to_string(cap_labels.size()) + " labels (must be equal)");
  if (!(p.min_angle_deg > 0.0 && p.min_angle_deg <= 30.0))
    throw InvalidInput("cap_rims: min_angle_deg must be in (0, 30], got " +
                       std::to_string(p.min_angle_deg));
  if (!(p.size_factor > 0.0))
    throw InvalidInput("cap_rims: size_factor must be positive, got " +
                       std::to_string(p.size_factor));
  validate_mesh(truncated, "cap_rims");
  const double tol = 1e-9 * bounding_box(truncated).diagonal();
  TriMesh out = truncated;
  if (out.face_labels.empty()) out.face_labels.assign(out.triangles.size(), 1);
  for (size_t k = 0; k < rims.size(); ++k) {
    const std::string where = "cap_rims: cap " + std::to_string(k);
    const auto& rim = rims[k];
    Vec3 n = planes[k].normal;
    if (!n.allFinite() || n.norm() == 0.0) throw InvalidInput(where + ": the plane normal is zero");
    n.normalize();
    if (rim.size() < 3)
      throw InvalidInput(where + ": a rim needs at least 3 vertices, got " +
                         std::to_string(rim.size()));
    for (int32_t v : rim) {
      if (v < 0 || v >= truncated.num_vertices())
        throw InvalidInput(where + ": rim vertex " + std::to_string(v) + " out of range");
      const double dist = std::abs(n.dot(truncated.points[v] - planes[k].point));
      if (dist > tol) {
        std::ostringstream os;
        os << where << ": rim vertex " << v << " " << format_point(truncated.points[v]) << " is "
           << dist << " off its plane";
        throw InvalidInput(os.str());
      }
    }
    CutPlane plane = planes[k];
    plane.normal = n;
    RimCap cap = triangulate_rim(out.points, rim, plane, out.num_vertices(), p, where);
    out.points.insert(out.points.end(), cap.points.begin(), cap.points.end());
    out.triangles.insert(out.triangles.end(), cap.triangles.begin(), cap.triangles.end());
    out.face_labels.insert(out.face_labels.end(), cap.triangles.size(), cap_labels[k]);
  }
  return out;
}

}  // namespace arbor
