// libFuzzer target: find_outlets (outlets/find_outlets.h) and truncate_and_cap
// (outlets/cap.h) on small surfaces that pass the stage's input checks. The input does not
// describe a mesh: it perturbs one of three closed manifold base shapes, so that nearly
// every input is a valid closed surface (the connectivity is never changed):
//   byte 0      base shape (capsule, flat-end capsule, Y bifurcation) and parameter set
//   byte 1      anisotropic stretch of the whole shape (x and y factors, 0.5 .. 2)
//   then 5 bytes per edit: vertex (u16, modulo V), dx dy dz (i8 each) scaled so that one
//               unit is 1/127 of 0.45 median edge length (repeated edits add up).
// Accepted results must be closed, manifold and outward (the contract of truncate_and_cap);
// refusals must be arbormesh errors with one-line messages.
#include <omp.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/mesh_check.h"
#include "core/orientation.h"
#include "core/shapes.h"
#include "fuzz_common.h"
#include "outlets/cap.h"
#include "outlets/find_outlets.h"
#include "outlets/truncate_and_cap.h"
#include "phantoms/phantom.h"
#include "surface/extract.h"

namespace {

struct Base {
  arbor::TriMesh mesh;
  double edge = 0;  // median edge length
};

double median_edge(const arbor::TriMesh& m) {
  std::vector<double> e;
  for (const arbor::Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) e.push_back((m.points[t[k]] - m.points[t[(k + 1) % 3]]).norm());
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

const std::vector<Base>& bases() {
  static const std::vector<Base> b = [] {
    std::vector<arbor::TriMesh> meshes;
    meshes.push_back(arbor::make_capsule(1.0, 3.0, 12));
    meshes.push_back(arbor::make_capsule_flat_end(1.0, 3.0, 12));
    // A Y of radius 1 through marching cubes of its signed distance (0.4 mm voxels).
    const arbor::PhantomTree y = arbor::make_y_bifurcation(1.0, 35.0);
    const arbor::ImageGeometry g = arbor::phantom_geometry(y, 0.4);
    meshes.push_back(arbor::extract_isosurface(arbor::signed_distance_field(y, g), 0.0));
    std::vector<Base> out;
    for (auto& m : meshes) out.push_back({m, median_edge(m)});
    return out;
  }();
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  omp_set_num_threads(1);  // one thread: each input replays exactly
  (void)bases();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const Base& base = bases()[data[0] % 3];
  arbor::TriMesh mesh = base.mesh;
  const double sx = std::pow(2.0, ((data[1] & 15) - 7.5) / 7.5);
  const double sy = std::pow(2.0, ((data[1] >> 4) - 7.5) / 7.5);
  for (arbor::Vec3& p : mesh.points) p = arbor::Vec3(p.x() * sx, p.y() * sy, p.z());
  const double unit = 0.45 * base.edge / 127.0;
  for (size_t i = 2; i + 5 <= size; i += 5) {
    const uint32_t v = (uint32_t(data[i]) | uint32_t(data[i + 1]) << 8) % mesh.points.size();
    mesh.points[v] +=
        unit * arbor::Vec3(int8_t(data[i + 2]), int8_t(data[i + 3]), int8_t(data[i + 4]));
  }
  arbor::OutletParams params;
  params.threads = 1;
  switch ((data[0] / 3) % 4) {
    case 1:
      params.detect_flat_ends = false;
      break;
    case 2:
      params.growth_factor = 1.05, params.seed_curvature_ratio = 0.0;
      break;
    case 3:
      params.smooth_cut_normals = false, params.canonical_order = false;
      break;
    default:
      break;
  }
  const std::string what = "fuzzed surface";
  arbor::Topology topo;
  try {
    // The CLI's input checks (workflows/stages.cpp run_outlets); a refusal ends the run.
    topo = arbor::require_closed_manifold(mesh, what);
    arbor::orient_outward(mesh, topo);
  } catch (const arbor::InvalidInput& e) {
    arbor::fuzz::check_one_line(e, what + ": ");
    return 0;
  }
  arbor::fuzz::expect_clean(
      [&] {
        const arbor::OutletResult found = arbor::find_outlets(mesh, topo, params);
        std::vector<arbor::CutPlane> cuts;
        for (const arbor::Tip& t : found.tips) {
          if (!t.center.allFinite() || !t.normal.allFinite() || !std::isfinite(t.radius))
            arbor::fuzz::finding("find_outlets returned a non-finite tip");
          cuts.push_back({t.center, t.normal, t.radius});
        }
        const arbor::CappedSurface capped = arbor::truncate_and_cap(mesh, topo, cuts);
        try {
          const arbor::MeshReport r = arbor::check_mesh(capped.mesh, "capped");
          if (!r.closed || !r.outward)
            arbor::fuzz::finding(
                "truncate_and_cap returned a surface that is not closed and outward");
        } catch (const arbor::InvalidInput& e) {
          arbor::fuzz::finding(std::string("truncate_and_cap returned a bad surface: ") + e.what());
        }
      },
      "");
  return 0;
}
