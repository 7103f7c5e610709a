#include "volume/tet_mesh.h"

#include <algorithm>
#include <array>
#include <string>

#include "core/errors.h"

namespace arbor {

double tet_volume(const TetMesh& mesh, int64_t t) {
  const auto& k = mesh.tets[t];
  const Vec3& a = mesh.points[k[0]];
  return (mesh.points[k[1]] - a).dot((mesh.points[k[2]] - a).cross(mesh.points[k[3]] - a)) / 6.0;
}

std::vector<int32_t> boundary_ids(const TetMesh& mesh) {
  std::vector<int32_t> ids = mesh.boundary_labels;
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

void validate_tet_mesh(const TetMesh& mesh, const std::string& what) {
  const int64_t np = mesh.num_points();
  if (mesh.tets.empty()) throw InvalidInput(what + ": the mesh has no tetrahedra");
  for (size_t t = 0; t < mesh.tets.size(); ++t)
    for (int32_t v : mesh.tets[t])
      if (v < 0 || v >= np)
        throw InvalidInput(what + ": tetrahedron " + std::to_string(t) + " refers to vertex " +
                           std::to_string(v) + " of " + std::to_string(np));
  const size_t nf = mesh.boundary_faces.size();
  if (mesh.boundary_labels.size() != nf || mesh.boundary_face_tet.size() != nf)
    throw InvalidInput(what + ": " + std::to_string(nf) + " boundary faces but " +
                       std::to_string(mesh.boundary_labels.size()) + " labels and " +
                       std::to_string(mesh.boundary_face_tet.size()) + " owning tets");
  for (size_t f = 0; f < nf; ++f) {
    for (int32_t v : mesh.boundary_faces[f])
      if (v < 0 || v >= np)
        throw InvalidInput(what + ": boundary face " + std::to_string(f) + " refers to vertex " +
                           std::to_string(v) + " of " + std::to_string(np));
    const int32_t t = mesh.boundary_face_tet[f];
    if (t < 0 || t >= mesh.num_tets())
      throw InvalidInput(what + ": boundary face " + std::to_string(f) + " is owned by tet " +
                         std::to_string(t) + " of " + std::to_string(mesh.num_tets()));
  }
}

std::vector<int32_t> tet_face_neighbours(const TetMesh& m, const std::string& what) {
  // Faces bucketed by their smallest corner in tet order, each bucket sorted by the other
  // two corners then by face: the order of all faces sorted by (sorted corners, tet).
  const int64_t nt = m.num_tets(), np = m.num_points();
  const auto sorted_face = [&m](int64_t t, int i) {
    const auto& k = m.tets[t];
    std::array<int32_t, 3> f{k[(i + 1) % 4], k[(i + 2) % 4], k[(i + 3) % 4]};
    if (f[0] > f[1]) std::swap(f[0], f[1]);
    if (f[1] > f[2]) std::swap(f[1], f[2]);
    if (f[0] > f[1]) std::swap(f[0], f[1]);
    return f;
  };
  std::vector<int64_t> start(static_cast<size_t>(np + 1), 0);
  for (int64_t t = 0; t < nt; ++t)
    for (int i = 0; i < 4; ++i) ++start[sorted_face(t, i)[0] + 1];
  for (int64_t v = 0; v < np; ++v) start[v + 1] += start[v];
  struct Entry {
    int32_t b, c;  // the two larger corners
    int64_t face;  // 4t + i
  };
  std::vector<Entry> entry(static_cast<size_t>(4 * nt));
  {
    std::vector<int64_t> next(start.begin(), start.end() - 1);
    for (int64_t t = 0; t < nt; ++t)
      for (int i = 0; i < 4; ++i) {
        const std::array<int32_t, 3> f = sorted_face(t, i);
        entry[next[f[0]]++] = {f[1], f[2], 4 * t + i};
      }
  }
  const auto same = [](const Entry& x, const Entry& y) { return x.b == y.b && x.c == y.c; };
  std::vector<int32_t> nb(static_cast<size_t>(4 * nt), -1);
  std::vector<char> crowded(static_cast<size_t>(np), 0);
#pragma omp parallel for schedule(dynamic, 1024)
  for (int64_t v = 0; v < np; ++v) {
    Entry* b = entry.data() + start[v];
    Entry* e = entry.data() + start[v + 1];
    std::sort(b, e, [](const Entry& x, const Entry& y) {
      return x.b != y.b ? x.b < y.b : x.c != y.c ? x.c < y.c : x.face < y.face;
    });
    for (Entry* i = b; i < e;) {
      Entry* j = i + 1;
      while (j < e && same(*i, *j)) ++j;
      if (j - i == 2) {
        nb[i[0].face] = static_cast<int32_t>(i[1].face / 4);
        nb[i[1].face] = static_cast<int32_t>(i[0].face / 4);
      } else if (j - i > 2) {
        crowded[v] = 1;
      }
      i = j;
    }
  }
  for (int64_t v = 0; v < np; ++v) {
    if (!crowded[v]) continue;
    for (int64_t i = start[v], j = i; i < start[v + 1]; i = j) {
      while (j < start[v + 1] && same(entry[i], entry[j])) ++j;
      if (j - i > 2)
        throw InvalidInput(what + ": a face is shared by " + std::to_string(j - i) + " tets (tet " +
                           std::to_string(entry[i].face / 4) + ")");
    }
  }
  return nb;
}

}  // namespace arbor
