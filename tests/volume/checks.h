// Independent checks of a TetMesh used by several tests.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "volume/tet_mesh.h"

namespace arbor::test {

using FaceKey = std::array<int32_t, 3>;

inline FaceKey sorted_key(int32_t a, int32_t b, int32_t c) {
  FaceKey k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

/// Faces used by exactly one tet (sorted keys, sorted list), found by sorting all 4T faces.
inline std::vector<FaceKey> faces_used_once(const TetMesh& m) {
  std::vector<FaceKey> all;
  all.reserve(4 * m.tets.size());
  for (const auto& t : m.tets) {
    all.push_back(sorted_key(t[1], t[2], t[3]));
    all.push_back(sorted_key(t[0], t[2], t[3]));
    all.push_back(sorted_key(t[0], t[1], t[3]));
    all.push_back(sorted_key(t[0], t[1], t[2]));
  }
  std::sort(all.begin(), all.end());
  std::vector<FaceKey> once;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    while (j < all.size() && all[j] == all[i]) ++j;
    if (j - i == 1) once.push_back(all[i]);
    i = j;
  }
  return once;
}

/// The boundary_faces as sorted keys, in a sorted list (duplicates kept).
inline std::vector<FaceKey> boundary_keys(const TetMesh& m) {
  std::vector<FaceKey> keys;
  for (const Tri& f : m.boundary_faces) keys.push_back(sorted_key(f[0], f[1], f[2]));
  std::sort(keys.begin(), keys.end());
  return keys;
}

inline bool tet_has_face(const std::array<int32_t, 4>& t, const Tri& f) {
  for (int32_t v : f)
    if (std::find(t.begin(), t.end(), v) == t.end()) return false;
  return true;
}

}  // namespace arbor::test
