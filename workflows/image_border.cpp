#include "workflows/image_border.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "core/boundary_loops.h"
#include "core/errors.h"
#include "core/format.h"
#include "core/select.h"
#include "core/topology.h"

namespace arbor {
namespace {

// Per vertex, bit 2k (the low side) or 2k + 1 (the high side) of axis k when the vertex
// lies in the padding on that side.
std::vector<uint8_t> border_sides(const TriMesh& mesh, const ImageGeometry& g) {
  const Eigen::Matrix3d to_index = (g.direction * g.spacing.asDiagonal()).inverse();
  std::vector<uint8_t> side(mesh.points.size(), 0);
  for (size_t v = 0; v < mesh.points.size(); ++v) {
    const Vec3 ijk = to_index * (mesh.points[v] - g.origin);
    for (int k = 0; k < 3; ++k) {
      if (ijk[k] < -0.25) side[v] |= uint8_t(1u << (2 * k));
      if (ijk[k] > static_cast<double>(g.size[k]) - 0.75) side[v] |= uint8_t(1u << (2 * k + 1));
    }
  }
  return side;
}

uint64_t edge_key(int32_t a, int32_t b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

// The share of a face's area that the mask must still cover one equivalent radius inside
// the image (within the reach of a vessel leaning up to the bound): a vessel's section
// goes on inside; a vessel cut along its length by the border (a half tube) does not.
constexpr double kInsideShare = 0.5;

// What a face's vessel does inside the image: the voxels of the mask reached from those
// under the face through the layers up to `depth` inside side (axis, low), within the
// index box [lo, hi] (set along `axis` by the depth), and of them those in the last layer:
// their count and their centroid, in index coordinates.
struct Inside {
  int64_t count = 0;
  Vec3 centroid = Vec3::Zero();
};

Inside vessel_inside(const MaskImage& mask, int axis, bool low, int64_t depth,
                     const std::vector<std::array<int64_t, 3>>& seeds, std::array<int64_t, 3> lo,
                     std::array<int64_t, 3> hi) {
  const ImageGeometry& g = mask.geometry;
  const auto layer = [&](int64_t d) { return low ? d : g.size[axis] - 1 - d; };
  lo[axis] = std::min(layer(0), layer(depth));
  hi[axis] = std::max(layer(0), layer(depth));
  const int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  std::vector<char> seen(nx * ny * nz, 0);
  const auto local = [&](const std::array<int64_t, 3>& v) {
    return (v[0] - lo[0]) + nx * ((v[1] - lo[1]) + ny * (v[2] - lo[2]));
  };
  std::vector<std::array<int64_t, 3>> stack;
  for (const auto& v : seeds)
    if (mask.at(v[0], v[1], v[2]) && !seen[local(v)]) seen[local(v)] = 1, stack.push_back(v);
  Inside in;
  while (!stack.empty()) {
    const std::array<int64_t, 3> v = stack.back();
    stack.pop_back();
    if (v[axis] == layer(depth)) ++in.count, in.centroid += Vec3(v[0], v[1], v[2]);
    for (int c = 0; c < 3; ++c)
      for (const int64_t step : {-1, 1}) {
        std::array<int64_t, 3> u = v;
        u[c] += step;
        if (u[c] < lo[c] || u[c] > hi[c] || seen[local(u)] || !mask.at(u[0], u[1], u[2])) continue;
        seen[local(u)] = 1;
        stack.push_back(u);
      }
  }
  if (in.count > 0) in.centroid /= static_cast<double>(in.count);
  return in;
}

}  // namespace

BorderFaces find_image_border_faces(const TriMesh& mesh, const MaskImage& mask,
                                    const OpenEndParams& p) {
  BorderFaces out;
  const ImageGeometry& g = mask.geometry;
  const Eigen::Matrix3d to_index = (g.direction * g.spacing.asDiagonal()).inverse();
  const double max_lean_deg = 90.0 - p.min_wall_angle_deg;
  const double reach = std::tan(std::min(max_lean_deg, 89.0) * M_PI / 180.0);
  const std::vector<uint8_t> side = border_sides(mesh, g);
  const int32_t nt = mesh.num_triangles();
  // A face's triangles: all three vertices in the padding on one side.
  std::vector<uint8_t> tside(nt, 0);
  for (int32_t t = 0; t < nt; ++t) {
    const Tri& f = mesh.triangles[t];
    const uint8_t common = side[f[0]] & side[f[1]] & side[f[2]];
    if (common) tside[t] = static_cast<uint8_t>(common & -common);  // the lowest bit
  }
  const Topology topo = build_topology(mesh);
  out.face.assign(nt, -1);
  out.pinned.assign(mesh.points.size(), 0);
  std::vector<int32_t> stack, members;
  for (int32_t s = 0; s < nt; ++s) {
    if (!tside[s] || out.face[s] >= 0) continue;
    const int32_t id = static_cast<int32_t>(out.centre.size());
    out.face[s] = id;
    stack.assign(1, s);
    members.clear();
    while (!stack.empty()) {
      const int32_t t = stack.back();
      stack.pop_back();
      members.push_back(t);
      for (int i = 0; i < 3; ++i) {
        const int32_t o = topo.opposite[3 * t + i];
        if (o < 0) continue;
        const int32_t u = he_face(o);
        if (out.face[u] < 0 && tside[u] == tside[s]) out.face[u] = id, stack.push_back(u);
      }
    }
    // Second moments of area: per triangle A/12 (9 m m^T + a a^T + b b^T + c c^T).
    double area = 0.0;
    Vec3 first = Vec3::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    const Vec3 o = mesh.points[mesh.triangles[s][0]];  // near the face, for round-off
    for (int32_t t : members) {
      const Tri& f = mesh.triangles[t];
      const Vec3 a = mesh.points[f[0]] - o, b = mesh.points[f[1]] - o, c = mesh.points[f[2]] - o;
      const double A = 0.5 * (b - a).cross(c - a).norm();
      const Vec3 m = (a + b + c) / 3.0;
      area += A;
      first += A * m;
      second +=
          A / 12.0 *
          (9.0 * m * m.transpose() + a * a.transpose() + b * b.transpose() + c * c.transpose());
    }
    double lean = 90.0;
    Vec3 centre = o;
    if (area > 0) {
      const Vec3 mu = first / area;
      centre = o + mu;
      const Eigen::Matrix3d C = second / area - mu * mu.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      const double major = es.eigenvalues()(2), minor = es.eigenvalues()(1);
      if (major > 0)
        lean = std::acos(std::sqrt(std::clamp(minor / major, 0.0, 1.0))) * 180.0 / M_PI;
    }
    out.centre.push_back(centre);
    out.side.push_back(__builtin_ctz(tside[s]));
    out.lean_deg.push_back(lean);
    std::ostringstream os;
    os.precision(3);
    // The vessel one equivalent radius inside: the mask reached from the voxels under the
    // face through the layers down to there, within the reach of a vessel leaning up to the
    // bound. It must cover half the face's area (a vessel cut along its length by the
    // border ends before), and its centroid's shift from the face's gives a second lean.
    const int bit = out.side.back(), axis = bit / 2;
    const bool low = bit % 2 == 0;
    const double r_eq = std::sqrt(area / M_PI);
    const int64_t depth = std::max<int64_t>(1, std::llround(r_eq / g.spacing[axis]));
    double share = 1.0;
    if (lean <= max_lean_deg && depth < g.size[axis]) {
      std::array<int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};
      Vec3 imin = Vec3::Constant(1e300), imax = Vec3::Constant(-1e300);
      std::vector<std::array<int64_t, 3>> seeds;
      for (int32_t t : members) {
        Vec3 tc = Vec3::Zero();
        for (int32_t v : mesh.triangles[t]) {
          const Vec3 ijk = to_index * (mesh.points[v] - g.origin);
          imin = imin.cwiseMin(ijk), imax = imax.cwiseMax(ijk);
          tc += ijk / 3.0;
        }
        std::array<int64_t, 3> q{};
        for (int c = 0; c < 3; ++c)
          q[c] = std::clamp<int64_t>(std::llround(tc[c]), 0, g.size[c] - 1);
        seeds.push_back(q);
      }
      for (int c = 0; c < 3; ++c) {
        const int64_t widen =
            static_cast<int64_t>(std::ceil(r_eq * (reach + 1.0) / g.spacing[c])) + 1;
        lo[c] = std::clamp<int64_t>(static_cast<int64_t>(std::floor(imin[c])) - widen, 0,
                                    g.size[c] - 1);
        hi[c] =
            std::clamp<int64_t>(static_cast<int64_t>(std::ceil(imax[c])) + widen, 0, g.size[c] - 1);
      }
      const Inside in = vessel_inside(mask, axis, low, depth, seeds, lo, hi);
      double cell = 1.0;
      for (int c = 0; c < 3; ++c)
        if (c != axis) cell *= g.spacing[c];
      share = static_cast<double>(in.count) * cell / area;
      if (in.count > 0) {
        Vec3 shift = g.direction * g.spacing.cwiseProduct(in.centroid) + g.origin - centre;
        const Vec3 n = g.direction.col(axis);
        shift -= n * n.dot(shift);
        const double along = static_cast<double>(depth) * g.spacing[axis];
        lean = std::max(lean, std::atan2(shift.norm(), along) * 180.0 / M_PI);
        out.lean_deg.back() = lean;
      }
    }
    if (lean > max_lean_deg)
      os << "its vessel leans " << lean << " deg from the border's normal (more than "
         << max_lean_deg << "), left to the outlet step's orthogonal cut";
    else if (share < kInsideShare)
      os << "the mask " << r_eq << " mm inside covers only " << share
         << " of its area (a vessel cut along its length?)";
    const std::string why = os.str();
    out.why.push_back(why);
    if (why.empty())
      for (int32_t t : members)
        for (int32_t v : mesh.triangles[t]) out.pinned[v] = 1;
  }
  return out;
}

BorderOpening open_image_border(const TriMesh& mesh, const BorderFaces& faces,
                                const OpenEndParams& p) {
  BorderOpening out;
  const int32_t nt = mesh.num_triangles();
  const std::vector<int32_t>& face = faces.face;
  out.faces = static_cast<int32_t>(faces.centre.size());
  if (static_cast<int32_t>(face.size()) != nt)
    throw InvalidInput("open_image_border: " + std::to_string(face.size()) + " face indices for " +
                       std::to_string(nt) + " triangles");
  if (out.faces == 0) {
    out.mesh = mesh;
    return out;
  }
  const Topology topo = build_topology(mesh);
  std::vector<std::string> why = faces.why;
  std::vector<int32_t> ring;
  std::vector<std::vector<int32_t>> rim(out.faces);  // per face: its rim vertices, ascending
  // A vertex on the rims of two faces, or on the wall twice round one face, would leave
  // the opened surface pinched there: such faces stay closed.
  for (int32_t v = 0; v < mesh.num_vertices(); ++v) {
    if (topo.vertex_out[v] < 0) continue;
    ring.clear();
    for_each_outgoing(mesh, topo, v, [&](int32_t h) { ring.push_back(face[he_face(h)]); });
    const size_t k = ring.size();
    int32_t f0 = -1, runs = 0;
    bool multi = false, walls = false;
    for (size_t i = 0; i < k; ++i) {
      if (ring[i] < 0) {
        walls = true;
        continue;
      }
      if (f0 < 0) f0 = ring[i];
      if (ring[i] != f0) multi = true;
      if (ring[(i + k - 1) % k] < 0) ++runs;
    }
    if (f0 >= 0 && walls && (multi || runs > 1))
      for (int32_t x : ring)
        if (x >= 0 && why[x].empty()) why[x] = "it touches another face or itself at a vertex";
    if (f0 >= 0 && walls && !multi) rim[f0].push_back(v);
  }
  // Two faces on different sides whose rims come within two rim edges of each other (a
  // vessel leaving through an edge of the image, cut by both sides) have cuts just inside
  // them that would meet: both stay closed.
  std::vector<double> edge(out.faces, 0.0);
  std::vector<Vec3> lo(out.faces, Vec3::Constant(1e300)), hi(out.faces, Vec3::Constant(-1e300));
  for (int32_t f = 0; f < out.faces; ++f) {
    for (int32_t v : rim[f])
      lo[f] = lo[f].cwiseMin(mesh.points[v]), hi[f] = hi[f].cwiseMax(mesh.points[v]);
    // The mean distance of a rim vertex to its nearest other rim vertex of the face: an edge.
    double sum = 0;
    int32_t n = 0;
    for (int32_t v : rim[f])
      for_each_outgoing(mesh, topo, v, [&](int32_t h) {
        const int32_t w = he_target(mesh, h);
        if (w > v && std::binary_search(rim[f].begin(), rim[f].end(), w))
          sum += (mesh.points[w] - mesh.points[v]).norm(), ++n;
      });
    edge[f] = n > 0 ? sum / n : 0.0;
  }
  for (int32_t a = 0; a < out.faces; ++a)
    for (int32_t b = a + 1; b < out.faces; ++b) {
      if ((!why[a].empty() && !why[b].empty()) || faces.side[a] == faces.side[b]) continue;
      const double d = 2.0 * std::max(edge[a], edge[b]);
      if (((lo[a] - hi[b]).array() > d).any() || ((lo[b] - hi[a]).array() > d).any()) continue;
      bool near = false;
      for (size_t i = 0; i < rim[a].size() && !near; ++i)
        for (int32_t w : rim[b])
          if ((mesh.points[rim[a][i]] - mesh.points[w]).norm() < d) {
            near = true;
            break;
          }
      if (!near) continue;
      for (const int32_t x : {a, b})
        if (why[x].empty())
          why[x] = "its rim comes within two edges of a face's on another side (" +
                   format_point(faces.centre[x == a ? b : a]) + ")";
    }
  // Open the others, then look at the holes left.
  std::vector<char> keep(nt);
  for (int32_t t = 0; t < nt; ++t) keep[t] = face[t] < 0 || !why[face[t]].empty();
  std::vector<int32_t> vmap;
  TriMesh opened = select_triangles(mesh, keep, &vmap);
  std::vector<int32_t> back(opened.points.size());
  for (size_t v = 0; v < vmap.size(); ++v)
    if (vmap[v] >= 0) back[vmap[v]] = static_cast<int32_t>(v);
  std::unordered_map<uint64_t, int32_t> face_edge;  // an opened triangle's half-edge → its face
  for (int32_t t = 0; t < nt; ++t)
    if (!keep[t])
      for (int i = 0; i < 3; ++i)
        face_edge[edge_key(mesh.triangles[t][i], mesh.triangles[t][(i + 1) % 3])] = face[t];
  const Topology otopo = build_topology(opened);
  std::vector<int32_t> loops(out.faces, 0);
  for (const std::vector<int32_t>& loop : boundary_loops(opened, otopo)) {
    const int32_t a = back[loop[0]], b = back[loop[1 % loop.size()]];
    const auto it = face_edge.find(edge_key(b, a));
    if (it == face_edge.end()) continue;  // a border the input had
    const int32_t f = it->second;
    if (++loops[f] > 1) continue;
    const std::string problem = open_end_problem(opened, otopo, loop, p);
    if (!problem.empty()) why[f] = "its hole could not be an outlet: " + problem;
  }
  bool more_kept = false;  // faces opened above that stay closed after all
  for (int32_t f = 0; f < out.faces; ++f) {
    if (why[f].empty() && loops[f] != 1) why[f] = "it is not a disc";
    if (why[f].empty()) {
      ++out.opened;
      out.opened_faces.push_back(f);
      continue;
    }
    more_kept = more_kept || loops[f] > 0;
    out.kept.push_back("face at " + format_point(faces.centre[f]) + ": " + why[f]);
  }
  if (!more_kept) {
    out.mesh = std::move(opened);
    return out;
  }
  for (int32_t t = 0; t < nt; ++t) keep[t] = face[t] < 0 || !why[face[t]].empty();
  out.mesh = select_triangles(mesh, keep);
  return out;
}

}  // namespace arbor
