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

MeshQuality mesh_quality(const TetMesh& mesh, const TriMesh& surface,
                         const std::vector<int32_t>* neighbours) {
  validate_tet_mesh(mesh, "mesh quality");
  StageLog log("volume: quality");
  // Per-element figures in parallel; sums reduced serially in element order, min, max and
  // counts in any order: the same numbers for any thread count.
  MeshQuality q;
  q.tets = mesh.num_tets();
  q.points = mesh.num_points();
  const int64_t nt = mesh.num_tets();
  std::vector<double> min_dihedral(mesh.tets.size()), max_dihedral(mesh.tets.size()),
      radius_edge(mesh.tets.size()), volumes(mesh.tets.size());
  std::vector<Vec3> centre(mesh.tets.size());
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < nt; ++t) {
    const auto& k = mesh.tets[t];
    const Vec3 &a = mesh.points[k[0]], &b = mesh.points[k[1]], &c = mesh.points[k[2]],
               &d = mesh.points[k[3]];
    tet_dihedral_range_deg(a, b, c, d, min_dihedral[t], max_dihedral[t]);
    radius_edge[t] = tet_radius_edge(a, b, c, d);
    volumes[t] = (b - a).dot((c - a).cross(d - a)) / 6.0;
    centre[t] = 0.25 * (a + b + c + d);
  }
  std::vector<char> on_surface(mesh.points.size(), 0);
  for (const Tri& f : mesh.boundary_faces)
    for (int32_t v : f) on_surface[v] = 1;
  q.min_dihedral_deg = 180.0;
  q.max_dihedral_deg = 0.0;
  double volume = 0.0;
  for (int64_t t = 0; t < nt; ++t) {
    const double lo = min_dihedral[t];
    if (lo < 10.0) {
      const auto& k = mesh.tets[t];
      ++q.tets_below_10_deg;
      q.tets_below_10_deg_all_on_surface +=
          on_surface[k[0]] && on_surface[k[1]] && on_surface[k[2]] && on_surface[k[3]];
    }
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, lo);
    q.max_dihedral_deg = std::max(q.max_dihedral_deg, max_dihedral[t]);
    volume += volumes[t];
  }
  q.volume = volume;
  q.median_dihedral_deg = percentile(min_dihedral, 50.0);
  for (double level : radius_edge_levels())
    q.radius_edge_percentiles.push_back(percentile(radius_edge, level));
  q.surface_volume = surface.triangles.empty() ? 0.0 : signed_volume(surface);

  {
    // OpenFOAM's face measures on the faces write_openfoam writes (foam_mesh): each
    // internal face once, as its lower tet's outward face, and the boundary faces. Max and
    // count do not depend on the order, so the reductions give the serial figures.
    if (neighbours && neighbours->size() != 4 * mesh.tets.size()) neighbours = nullptr;
    std::vector<int32_t> computed;
    if (!neighbours) computed = tet_face_neighbours(mesh);
    const std::vector<int32_t>& nb = neighbours ? *neighbours : computed;
    const double tiny = 1e-300;
    // primitiveMeshTools::faceSkewness of face `tri` (area vector sf, centre cf, cpf from
    // its owner's centre to cf), d from the owner's centre to the neighbour's (internal
    // face) or cpf's part along the normal (boundary face, where OpenFOAM's
    // boundaryFaceSkewness takes twice the internal floor of the normalising distance:
    // d reaches only the face, not a cell beyond it).
    const auto skewness = [&](const std::array<int32_t, 3>& tri, const Vec3& sf, const Vec3& cf,
                              const Vec3& cpf, const Vec3& d, double floor) {
      const Vec3 sv = cpf - (sf.dot(cpf) / (sf.dot(d) + tiny)) * d;
      const Vec3 sv_hat = sv / (sv.norm() + tiny);
      double fd = floor * d.norm() + tiny;
      for (int32_t v : tri) fd = std::max(fd, std::abs(sv_hat.dot(mesh.points[v] - cf)));
      return sv.norm() / fd;
    };
    double max_ortho = 0.0, max_skew = 0.0;
    int64_t over_70 = 0;
#pragma omp parallel for schedule(static) reduction(max : max_ortho, max_skew) \
    reduction(+ : over_70)
    for (int64_t t = 0; t < nt; ++t)
      for (int i = 0; i < 4; ++i) {
        const int32_t n = nb[4 * t + i];
        if (n <= t) continue;  // a boundary face, or the lower tet's
        const std::array<int32_t, 3> tri = outward_tet_face(mesh, static_cast<int32_t>(t), i);
        const Vec3 &a = mesh.points[tri[0]], &b = mesh.points[tri[1]], &c = mesh.points[tri[2]];
        const Vec3 sf = 0.5 * (b - a).cross(c - a), cf = (a + b + c) / 3.0;
        const Vec3 cpf = cf - centre[t];
        const Vec3 d = centre[n] - centre[t];
        const double ortho = std::clamp(d.dot(sf) / (d.norm() * sf.norm() + tiny), -1.0, 1.0);
        const double deg = std::acos(ortho) * 180.0 / M_PI;
        max_ortho = std::max(max_ortho, deg);
        over_70 += deg > 70.0;
        max_skew = std::max(max_skew, skewness(tri, sf, cf, cpf, d, 0.2));
      }
    const int64_t nbf = mesh.num_boundary_faces();
#pragma omp parallel for schedule(static) reduction(max : max_skew)
    for (int64_t f = 0; f < nbf; ++f) {
      const Tri& tri = mesh.boundary_faces[f];
      const Vec3 &a = mesh.points[tri[0]], &b = mesh.points[tri[1]], &c = mesh.points[tri[2]];
      const Vec3 sf = 0.5 * (b - a).cross(c - a), cf = (a + b + c) / 3.0;
      const Vec3 cpf = cf - centre[mesh.boundary_face_tet[f]];
      const Vec3 nrm = sf / (sf.norm() + tiny);
      const Vec3 d = nrm * nrm.dot(cpf);
      max_skew = std::max(max_skew, skewness(tri, sf, cf, cpf, d, 0.4));
    }
    q.max_non_orthogonality_deg = max_ortho;
    q.faces_non_orthogonal_over_70 = over_70;
    q.max_skewness = max_skew;
  }

  const std::vector<int32_t> ids = boundary_ids(mesh);
  for (int32_t id : ids) q.per_id.push_back({id, 0, 0.0});
  const int64_t nb = mesh.num_boundary_faces();
  std::vector<double> area(mesh.boundary_faces.size());
#pragma omp parallel for schedule(static)
  for (int64_t f = 0; f < nb; ++f) {
    const Tri& tri = mesh.boundary_faces[f];
    const Vec3& a = mesh.points[tri[0]];
    area[f] = 0.5 * (mesh.points[tri[1]] - a).cross(mesh.points[tri[2]] - a).norm();
  }
  for (int64_t f = 0; f < nb; ++f) {
    const auto it = std::lower_bound(ids.begin(), ids.end(), mesh.boundary_labels[f]);
    MeshQuality::Face& face = q.per_id[static_cast<size_t>(it - ids.begin())];
    face.faces += 1;
    face.area += area[f];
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
