// The band remesher behind remesh_band (outlets/band_remesh.h): its local operations
// (outlets/band_operations.cpp) and the passes that apply them (outlets/band_remesh.cpp).
// Internal to those two files.
#pragma once

#include <algorithm>
#include <vector>

#include "outlets/band_remesh.h"

namespace arbor::detail {

/// Lexicographic order of positions: breaks ties without looking at indices.
inline bool lex_less(const Vec3& p, const Vec3& q) {
  return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
}

// The local operations on one band, and the passes that apply them.
class BandRemesher {
 public:
  BandRemesher(BandMesh& band, const BandRemeshParams& p) : band_(band), p_(p) {}
  int64_t run();

 private:
  void build_fans();
  int32_t twin(int32_t t, int32_t a, int32_t b) const;
  bool edge_exists(int32_t a, int32_t b) const;
  double quality(int32_t t) const;
  Vec3 normal(int32_t t) const;
  bool on_any_rim(int32_t v) const {
    return on_rim_[v] ||
           (static_cast<size_t>(v) < band_.on_other_rim.size() && band_.on_other_rim[v]);
  }
  double height(const Vec3& p) const { return band_.plane_normal.dot(p - band_.plane_point); }
  bool rim_simple_after(int32_t x, int32_t y, const Vec3& p) const;
  bool try_collapse(int32_t x, int32_t y, const Vec3& p);
  bool try_flip(int32_t t, int i);
  bool try_move(int32_t v, const Vec3& p);
  bool try_split_rim_edge(int32_t x, int32_t y);
  void renumber_rim() {
    for (size_t s = 0; s < band_.rim.size(); ++s) rim_pos_[band_.rim[s]] = static_cast<int32_t>(s);
  }
  // The passes of one round (see remesh_band).
  void collapse_short_rim_edges();
  void split_long_rim_edges();
  void collapse_short_inner_edges();
  void flip_edges();
  void relax_vertices();

  BandMesh& band_;
  const BandRemeshParams& p_;
  double rim_edge_mean_ = 0.0;                            // mean rim edge length at the start
  std::vector<char> on_rim_;                              // per vertex: on this band's rim
  std::vector<int32_t> rim_pos_;                          // per vertex: index in band_.rim, or -1
  std::vector<int32_t> fan_start_, fan_tris_, fan_fill_;  // vertex → triangles (compressed rows)
  // Per vertex: a neighbour mark (neighbour_mark_ == mark_value_: marked).
  std::vector<int32_t> neighbour_mark_;
  int32_t mark_value_ = 0;
  // Per vertex: touched by an operation since the fans were built (touched_ == fan_round_);
  // such a vertex's fan is stale and it takes no further operation until the next build.
  std::vector<int32_t> touched_;
  int32_t fan_round_ = 0;
  std::vector<double> quality_;  // smallest angle per triangle, refreshed before the flips
  int64_t ops_ = 0;

  struct Candidate {
    double key;
    Vec3 where;  // ties of key are broken by this position
    int32_t x, y;
  };
  std::vector<Candidate> cands_;
  void sort_candidates() {
    std::sort(cands_.begin(), cands_.end(), [](const Candidate& p, const Candidate& q) {
      if (p.key != q.key) return p.key < q.key;
      return lex_less(p.where, q.where);
    });
  }
};

}  // namespace arbor::detail
