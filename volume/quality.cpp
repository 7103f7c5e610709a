#include "volume/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry.h"
#include "core/log.h"
#include "volume/write_openfoam.h"

namespace arbor {
namespace {

// Nearest-rank percentile of v (which it reorders); pct in (0, 100].
double percentile(std::vector<double>& v, double pct) {
  if (v.empty()) return 0.0;
  // pct·n/100 in this order is exact for the levels used (99.9 % of 1000 is 999, not
  // 999.0000000000001 as 0.999·1000 would round).
  const double rank = std::ceil(pct * static_cast<double>(v.size()) / 100.0);
  const size_t k = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

void tet_dihedral_range_deg(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                            double& min_deg, double& max_deg) {
  // Face normals pointing outward (face i is opposite vertex i).
  const Vec3 p[4] = {a, b, c, d};
  Vec3 n[4];
  for (int i = 0; i < 4; ++i) {
    const Vec3& q0 = p[(i + 1) % 4];
    const Vec3& q1 = p[(i + 2) % 4];
    const Vec3& q2 = p[(i + 3) % 4];
    Vec3 m = (q1 - q0).cross(q2 - q0);
    if (m.dot(p[i] - q0) > 0) m = -m;
    const double len = m.norm();
    n[i] = len > 0 ? Vec3(m / len) : Vec3::Zero();
  }
  min_deg = 180.0, max_deg = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      // The interior dihedral angle at the edge shared by faces i and j is π minus the
      // angle between their outward normals.
      const double cosang = std::clamp(-n[i].dot(n[j]), -1.0, 1.0);
      const double deg = std::acos(cosang) * 180.0 / M_PI;
      min_deg = std::min(min_deg, deg);
      max_deg = std::max(max_deg, deg);
    }
}

double tet_radius_edge(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  const double det = 2.0 * u.dot(v.cross(w));
  const double lmin2 =
      std::min({u.squaredNorm(), v.squaredNorm(), w.squaredNorm(), (c - b).squaredNorm(),
                (d - b).squaredNorm(), (d - c).squaredNorm()});
  if (det == 0 || lmin2 == 0) return std::numeric_limits<double>::infinity();
  // Circumcentre relative to a: (|u|² v×w + |v|² w×u + |w|² u×v) / (2 u·(v×w)).
  const Vec3 r =
      (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u) + w.squaredNorm() * u.cross(v)) /
      det;
  return r.norm() / std::sqrt(lmin2);
}

MeshQuality mesh_quality(const TetMesh& mesh, const TriMesh& surface) {
  StageLog log("volume: quality");
  MeshQuality q;
  q.tets = mesh.num_tets();
  q.points = mesh.num_points();
  std::vector<double> min_dihedral(mesh.tets.size()), radius_edge(mesh.tets.size());
  q.min_dihedral_deg = 180.0;
  q.max_dihedral_deg = 0.0;
  double volume = 0.0;
  std::vector<char> on_surface(mesh.points.size(), 0);
  for (const Tri& f : mesh.boundary_faces)
    for (int32_t v : f) on_surface[v] = 1;
  for (size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto& k = mesh.tets[t];
    const Vec3 &a = mesh.points[k[0]], &b = mesh.points[k[1]], &c = mesh.points[k[2]],
               &d = mesh.points[k[3]];
    double lo, hi;
    tet_dihedral_range_deg(a, b, c, d, lo, hi);
    min_dihedral[t] = lo;
    if (lo < 10.0) {
      ++q.tets_below_10_deg;
      q.tets_below_10_deg_all_on_surface +=
          on_surface[k[0]] && on_surface[k[1]] && on_surface[k[2]] && on_surface[k[3]];
    }
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, lo);
    q.max_dihedral_deg = std::max(q.max_dihedral_deg, hi);
    radius_edge[t] = tet_radius_edge(a, b, c, d);
    volume += (b - a).dot((c - a).cross(d - a)) / 6.0;
  }
  q.volume = volume;
  q.median_dihedral_deg = percentile(min_dihedral, 50.0);
  for (double level : radius_edge_levels())
    q.radius_edge_percentiles.push_back(percentile(radius_edge, level));
  q.surface_volume = surface.triangles.empty() ? 0.0 : signed_volume(surface);

  {
    // OpenFOAM's face measures on the same faces write_openfoam writes.
    const FoamMesh fm = foam_mesh(mesh, -1);
    std::vector<Vec3> centre(mesh.tets.size());
    for (size_t t = 0; t < mesh.tets.size(); ++t) {
      const auto& k = mesh.tets[t];
      centre[t] =
          0.25 * (mesh.points[k[0]] + mesh.points[k[1]] + mesh.points[k[2]] + mesh.points[k[3]]);
    }
    const double tiny = 1e-300;
    for (size_t f = 0; f < fm.faces.size(); ++f) {
      const auto& tri = fm.faces[f];
      const Vec3 &a = mesh.points[tri[0]], &b = mesh.points[tri[1]], &c = mesh.points[tri[2]];
      const Vec3 sf = 0.5 * (b - a).cross(c - a), cf = (a + b + c) / 3.0;
      const Vec3 cpf = cf - centre[fm.owner[f]];
      Vec3 d;
      if (f < fm.neighbour.size()) {
        d = centre[fm.neighbour[f]] - centre[fm.owner[f]];
        const double ortho = std::clamp(d.dot(sf) / (d.norm() * sf.norm() + tiny), -1.0, 1.0);
        const double deg = std::acos(ortho) * 180.0 / M_PI;
        q.max_non_orthogonality_deg = std::max(q.max_non_orthogonality_deg, deg);
        q.faces_non_orthogonal_over_70 += deg > 70.0;
      } else {
        const Vec3 n = sf / (sf.norm() + tiny);
        d = n * n.dot(cpf);
      }
      // primitiveMeshTools::faceSkewness.
      const Vec3 sv = cpf - (sf.dot(cpf) / (sf.dot(d) + tiny)) * d;
      const Vec3 sv_hat = sv / (sv.norm() + tiny);
      double fd = 0.2 * d.norm() + tiny;
      for (int32_t v : tri) fd = std::max(fd, std::abs(sv_hat.dot(mesh.points[v] - cf)));
      q.max_skewness = std::max(q.max_skewness, sv.norm() / fd);
    }
  }

  const std::vector<int32_t> ids = boundary_ids(mesh);
  for (int32_t id : ids) q.per_id.push_back({id, 0, 0.0});
  for (size_t f = 0; f < mesh.boundary_faces.size(); ++f) {
    const auto it = std::lower_bound(ids.begin(), ids.end(), mesh.boundary_labels[f]);
    MeshQuality::Face& face = q.per_id[static_cast<size_t>(it - ids.begin())];
    const Tri& tri = mesh.boundary_faces[f];
    const Vec3& a = mesh.points[tri[0]];
    face.faces += 1;
    face.area += 0.5 * (mesh.points[tri[1]] - a).cross(mesh.points[tri[2]] - a).norm();
  }
  log.finish("min dihedral " + std::to_string(q.min_dihedral_deg) + " deg");
  return q;
}

nlohmann::json quality_json(const MeshQuality& q) {
  nlohmann::json j;
  j["format"] = "arbormesh.mesh-quality/1";
  j["tets"] = q.tets;
  j["points"] = q.points;
  j["min_dihedral_deg"] = q.min_dihedral_deg;
  j["median_dihedral_deg"] = q.median_dihedral_deg;
  j["max_dihedral_deg"] = q.max_dihedral_deg;
  j["tets_below_10_deg"] = q.tets_below_10_deg;
  j["tets_below_10_deg_all_on_surface"] = q.tets_below_10_deg_all_on_surface;
  j["openfoam"] = {{"max_non_orthogonality_deg", q.max_non_orthogonality_deg},
                   {"severely_non_orthogonal_faces", q.faces_non_orthogonal_over_70},
                   {"max_skewness", q.max_skewness}};
  nlohmann::json re = nlohmann::json::object();
  static const char* keys[] = {"p50", "p90", "p99", "p99.9", "max"};
  for (size_t i = 0; i < q.radius_edge_percentiles.size() && i < 5; ++i)
    re[keys[i]] = q.radius_edge_percentiles[i];
  j["radius_edge"] = re;
  j["volume"] = q.volume;
  j["surface_volume"] = q.surface_volume;
  j["volume_relative_difference"] =
      q.surface_volume != 0 ? (q.volume - q.surface_volume) / q.surface_volume : 0.0;
  nlohmann::json faces = nlohmann::json::array();
  for (const auto& f : q.per_id)
    faces.push_back({{"id", f.id}, {"faces", f.faces}, {"area", f.area}});
  j["surfaces"] = faces;
  return j;
}

}  // namespace arbor
