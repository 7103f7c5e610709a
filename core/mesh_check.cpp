#include "core/mesh_check.h"

#include <sstream>

#include "core/boundary_loops.h"
#include "core/components.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/orientation.h"

namespace arbor {

namespace {

// Valid arrays and a manifold topology, errors prefixed with `what`.
Topology checked_topology(const TriMesh& mesh, const std::string& what) {
  validate_mesh(mesh, what);
  try {
    return build_topology(mesh);
  } catch (const TopologyError& e) {
    throw TopologyError(what + ": " + e.what());
  }
}

}  // namespace

MeshReport check_mesh(const TriMesh& mesh, const std::string& what) {
  const Topology topo = checked_topology(mesh, what);
  MeshReport r;
  r.vertices = mesh.num_vertices();
  r.triangles = mesh.num_triangles();
  r.border_edges = count_border_edges(topo);
  r.closed = r.border_edges == 0;
  r.components = connected_components(mesh, topo).count;
  r.euler = euler_characteristic(mesh, topo);
  r.area = surface_area(mesh);
  if (r.closed) {
    r.volume = signed_volume(mesh);
    r.outward = is_outward(mesh, topo);
  }
  return r;
}

Topology require_manifold(const TriMesh& mesh, const std::string& what) {
  return checked_topology(mesh, what);
}

Topology require_closed_manifold(const TriMesh& mesh, const std::string& what) {
  Topology topo = checked_topology(mesh, what);
  for (size_t h = 0; h < topo.opposite.size(); ++h) {
    if (topo.opposite[h] >= 0) continue;
    const int32_t v = he_origin(mesh, static_cast<int32_t>(h));
    const Vec3& p = mesh.points[v];
    std::ostringstream os;
    os << what << ": the surface is open (" << count_border_edges(topo) << " border edges in "
       << boundary_loops(mesh, topo).size() << " holes), e.g. at vertex " << v << " (" << p.x()
       << ", " << p.y() << ", " << p.z() << ")";
    throw InvalidInput(os.str());
  }
  return topo;
}

}  // namespace arbor
