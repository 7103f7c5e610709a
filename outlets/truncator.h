// The work behind truncate_surface (outlets/truncate.h), internal to its files: the loop
// of each cut and the tip beyond it (outlets/truncate_loop.cpp), the planar rim
// (outlets/truncate_rim.cpp), and the run over all cuts, the bands next to the rims and
// the compaction of the result (outlets/truncate.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/format.h"
#include "core/topology.h"
#include "core/tri_mesh.h"
#include "core/vertex_grid.h"
#include "outlets/band_remesh.h"
#include "outlets/truncate.h"

namespace arbor::detail {

/// Where a vertex of a loop triangle ends up: kept, moved onto the plane, or removed.
enum VertexClass : char { kKept = 0, kOnPlane = 1, kRemoved = 2 };

/// All per-cut work, with scratch arrays sized once for the whole mesh. Vertex ids of the
/// "combined" mesh are the input's vertices, then the new points (new_points_) after them.
class Truncator {
 public:
  Truncator(const TriMesh& m, const Topology& topo, const TruncateParams& p);
  CutResult run(const std::vector<CutPlane>& cuts_in);

 private:
  // --- the current cut's plane
  Vec3 plane_point_, plane_normal_;
  /// Signed distance of input vertex v from the plane (> 0: beyond, on the tip's side).
  double height(int32_t v) const { return plane_normal_.dot(mesh_.points[v] - plane_point_); }
  bool beyond(int32_t v) const { return height(v) > 0.0; }
  /// The half-edge of triangle t that crosses the plane from the kept side out, or -1.
  int32_t exit_half_edge(int32_t t) const {
    for (int i = 0; i < 3; ++i) {
      const int32_t h = 3 * t + i;
      if (!beyond(he_origin(mesh_, h)) && beyond(he_target(mesh_, h))) return h;
    }
    return -1;
  }
  /// Where half-edge h crosses the plane (projected onto it).
  Vec3 crossing_point(int32_t h) const {
    const int32_t a = he_origin(mesh_, h), b = he_target(mesh_, h);
    const double da = height(a), db = height(b);
    const double t = da / (da - db);
    Vec3 x = mesh_.points[a] + t * (mesh_.points[b] - mesh_.points[a]);
    return x - plane_normal_ * plane_normal_.dot(x - plane_point_);
  }
  /// The fraction of half-edge h, from its origin, at which it crosses the plane.
  double crossing_fraction(int32_t h) const {
    const double da = height(he_origin(mesh_, h)), db = height(he_target(mesh_, h));
    return da / (da - db);
  }

  // --- loop finding and the removed tip (truncate_loop.cpp)
  bool find_loop(int32_t k, const CutPlane& cut, std::string& why);
  bool flood(int32_t k, double radius, std::string& why);

  // --- the planar rim (truncate_rim.cpp)
  bool shape_rim(int32_t k, std::string& why);
  bool shape_rim_once(int32_t k, bool allow_moves, std::string& why);
  void merge_short_rim_edges(int32_t k);
  char vertex_class(int32_t v, int32_t k) const {
    return vertex_owner_[v] == k ? vertex_class_[v]
                                 : static_cast<char>(beyond(v) ? kRemoved : kKept);
  }
  // Fragments of loop triangle t (index i in the loop): point refs >= 0 are vertices,
  // < 0 are crossing points -(j+1) of loop edge j. Returns the count of triangles.
  int fragments(int32_t k, int32_t i, std::array<int32_t, 6>& out) const;
  Vec3 ref_pos(int32_t r) const { return r >= 0 ? positions_[r] : crossing_points_[-r - 1]; }
  /// The smallest angle of the kept triangles around vertex v as the rim stands.
  double fan_quality(int32_t k, int32_t v) const;

  // --- the bands next to the rims (truncate.cpp; the remeshing is remesh_band's)
  void improve_bands(const std::vector<CutPlane>& cuts);
  bool improve_band(int32_t a, const CutPlane& cut);
  Vec3 combined_position(int32_t g) const {
    return g < mesh_.num_vertices() ? positions_[g] : new_points_[g - mesh_.num_vertices()];
  }
  int32_t band_local(int32_t g);
  void band_add_triangle(const Tri& f, int32_t label, int32_t source);
  CutResult compact();

  const TriMesh& mesh_;
  const Topology& topo_;
  TruncateParams params_;
  VertexGrid vertex_grid_;
  double slab_half_width_ = 0.0;  // the longest edge: loop seeds lie this near the plane

  // Per input triangle.
  std::vector<int32_t> trace_stamp_;  // the last cut whose loop tracing visited it
  std::vector<int32_t> loop_owner_;   // the cut whose loop crosses it, or -1
  std::vector<int32_t> loop_index_;   // its index in that loop
  std::vector<int32_t> flood_stamp_;  // 2k: removed side of cut k reached it; 2k+1: kept side
  std::vector<int32_t> fan_stamp_;    // visited by the fan_stamp_next_-th rim edge gathering
  int32_t fan_stamp_next_ = 0;
  std::vector<int32_t> fan_taken_by_;    // cut k whose rim merge copied it into rim_fragments_
  std::vector<int32_t> taken_fan_tris_;  // the current cut's such triangles
  std::vector<char> removed_;            // dropped from the result (cut, tip, or replaced)
  // Per input vertex.
  std::vector<int32_t> vertex_owner_;        // the cut whose loop triangle holds it, or -1
  std::vector<char> vertex_class_;           // VertexClass, for vertices of loop triangles
  std::vector<double> best_move_fraction_;   // shortest move onto the plane (edge fraction)
  std::vector<int32_t> best_move_crossing_;  // the loop crossing it moves to
  std::vector<Vec3> positions_;              // input positions, moved ones on the plane

  // Loops of all cuts, flat: exit half-edges (kept → removed) of the loop triangles, in order.
  std::vector<int32_t> loop_half_edges_, loop_begin_, loop_end_;
  std::vector<int32_t> candidate_half_edges_;
  std::vector<int32_t> removed_queue_, kept_queue_;
  std::vector<int32_t> removed_region_;  // the tip of the current cut

  // The current cut's loop (index i = crossing edge i = exit of loop triangle i).
  std::vector<int32_t> loop_tris_, loop_kept_ends_, loop_removed_ends_;
  std::vector<double> loop_crossing_t_;  // crossing fraction from the kept end
  std::vector<Vec3> crossing_points_;    // exactly on the plane
  std::vector<int32_t> rim_refs_;        // the rim, as point refs (see fragments)
  // Kept triangles near the rim: 3 refs and the input triangle whose label they carry.
  std::vector<std::array<int32_t, 4>> rim_fragments_;
  std::vector<std::array<int32_t, 2>> near_rim_edges_, rim_edges_;

  // The bands.
  std::vector<int32_t> band_local_id_;  // combined vertex id → band-local id, or -1
  std::vector<int32_t> rim_owner_;      // combined vertex id → the rim holding it, or -1
  std::vector<int32_t> band_stamp_;     // input triangle → the last band that took it
  BandMesh band_;
  std::vector<int32_t> band_global_;  // band-local → combined vertex id (-1: new)
  std::vector<int32_t> band_source_;  // band triangle → input triangle t, or -1 − new triangle

  // Output accumulation.
  std::vector<Vec3> new_points_;
  std::vector<Tri> new_tris_;
  std::vector<int32_t> new_labels_;
  std::vector<char> new_dead_;
  std::vector<int32_t> rim_tris_begin_, rim_tris_end_;  // per rim: its range in new_tris_
  std::vector<std::vector<int32_t>> rims_;              // combined vertex ids
  std::vector<int32_t> accepted_;
  std::vector<std::string> rejected_;
  std::vector<int32_t> rejected_index_;
  std::vector<std::string> rejected_reason_;
};

}  // namespace arbor::detail
