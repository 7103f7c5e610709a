// Automatic identification of the tips (outlets) of a tree-like surface
// (Jiao, Einstein, Dyedov & Carson 2009; DESIGN.md §3 steps 1–7). Entry point of the CLI.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/topology.h"
#include "outlets/outlet_params.h"

namespace arbor {

struct Tip {
  Vec3 center;    ///< a point of the cut plane on the tube axis (the plane point)
  Vec3 normal;    ///< unit plane normal pointing out of the kept domain (towards the tip end)
  double radius;  ///< radius estimate of the tube at the cut
  double min_angle_deg;  ///< minimum angle between the plane and the surface along the cut
  std::vector<int32_t> triangles;  ///< triangles on or beyond the plane inside the sphere (sorted)
  int32_t seed_vertex;  ///< seed vertex (input numbering); for a flat end a vertex of its face
};

/// Wall seconds per step of find_outlets.
struct OutletTimings {
  double prepare = 0;    ///< input checks, canonical reordering, orientation check
  double curvature = 0;  ///< curvatures, ICC field, components (make_tip_context)
  double seeds = 0;      ///< seed selection and sorting
  double flat_ends = 0;  ///< flat-end detection and its planes
  double growth = 0;     ///< sphere growth and, for grown tips, their cut planes (steps 5–7)
  double total = 0;
};

struct OutletResult {
  std::vector<Tip> tips;
  OutletTimings timings;
  std::vector<std::string> warnings;
};

/// Finds every tip of the surface and its cut plane.
/// Preconditions: a closed, manifold surface; `topo` built from `mesh` (throws
/// InvalidInput, naming a border vertex, for an open surface). Inward-oriented components
/// are flipped on an internal copy (with a warning in the result).
/// Throws StageError "find_outlets: no tips found" for a surface without tips (sphere,
/// torus). Rounded tips (minimum containing sphere) and flat ends (a planar cap with a
/// sharp rim, e.g. a vessel cut by the image border; plane just inside the flat face)
/// are both found; a face on the image border behind which no orthogonal cut fits is an
/// end in its own plane where no grown tip reaches it (added last). Seeds inside a grown
/// tip are skipped, and so are the 1-ring of a
/// rejected seed and the core of a rejected tube band or junction patch (band_skip_share; their
/// seeds would grow the same patch). Tip.triangles is the disc beyond the final plane
/// reached from the seed (it lies within twice the final sphere radius, or the cut is
/// rejected). Overlapping tips are merged (the first found, i.e. the smallest
/// interior radius of curvature, is kept); a tip never contains a junction (its region
/// is a disc). Tips are sorted by radius descending, ties by centre coordinates; with
/// params.canonical_order the result does not depend on the vertex or triangle order of
/// the input nor on the number of threads. Near-linear time: O(V log V + Σ patch sizes).
OutletResult find_outlets(const TriMesh& mesh, const Topology& topo,
                          const OutletParams& params = {});

/// The canonical reordering used by find_outlets: vertices along a Morton curve of
/// their positions, triangles rotated to start at their smallest new vertex and sorted.
/// `old_of_new_vertex` / `old_of_new_triangle` map back to the input. O(V log V + T).
TriMesh reorder_canonical(const TriMesh& mesh, std::vector<int32_t>* old_of_new_vertex,
                          std::vector<int32_t>* old_of_new_triangle);

}  // namespace arbor
