#include "surface/extract.h"

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/components.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/topology.h"
#include "surface/vtk_convert.h"

namespace arbor {
namespace {

void check_geometry(const ImageGeometry& g, size_t voxels, const std::string& what) {
  for (int k = 0; k < 3; ++k)
    if (g.size[k] < 1)
      throw InvalidInput(what + ": image size " + std::to_string(g.size[0]) + " x " +
                         std::to_string(g.size[1]) + " x " + std::to_string(g.size[2]) +
                         " has an empty axis");
  if (static_cast<int64_t>(voxels) != g.num_voxels())
    throw InvalidInput(what + ": " + std::to_string(voxels) + " voxel values for a " +
                       std::to_string(g.size[0]) + " x " + std::to_string(g.size[1]) + " x " +
                       std::to_string(g.size[2]) + " image");
  for (int k = 0; k < 3; ++k)
    if (!(g.spacing[k] > 0) || !std::isfinite(g.spacing[k]))
      throw InvalidInput(what + ": spacing " + std::to_string(g.spacing[k]) + " along axis " +
                         std::to_string(k) + " is not positive");
  if (!g.origin.allFinite() || !g.direction.allFinite() ||
      !(std::abs(g.direction.determinant()) > 1e-9))
    throw InvalidInput(what + ": the image origin or direction matrix is not finite/invertible");
  if ((g.size[0] + 2) * (g.size[1] + 2) * (g.size[2] + 2) > (int64_t(1) << 31))
    throw InvalidInput(what + ": image too large for surface extraction (over 2^31 voxels)");
}

// Flying edges at `value` on the padded image (index frame, origin −1, unit spacing),
// then the physical frame and outward orientation.
TriMesh contour_padded(vtkImageData* image, double value, const ImageGeometry& g,
                       const ExtractParams& p, const std::string& what,
                       std::vector<ComponentSize>* left_out = nullptr) {
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  auto obs = vtkSmartPointer<VtkErrorObserver>::New();
  obs->watch(fe);
  fe->SetInputData(image);
  fe->SetNumberOfContours(1);
  fe->SetValue(0, value);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->InterpolateAttributesOff();
  fe->Update();
  if (obs->failed()) throw StageError(what + ": marching cubes failed: " + obs->message());
  vtkPolyData* out = fe->GetOutput();

  TriMesh mesh;
  vtkPoints* pts = out->GetPoints();
  const vtkIdType np = pts ? pts->GetNumberOfPoints() : 0;
  mesh.points.resize(np);
  const Eigen::Matrix3d m = g.direction * g.spacing.asDiagonal();
  for (vtkIdType i = 0; i < np; ++i) {
    double x[3];
    pts->GetPoint(i, x);
    mesh.points[i] = g.origin + m * Vec3(x[0], x[1], x[2]);
  }
  // Flying edges emits triangles counter-clockwise seen from the low-value side, i.e.
  // outward for "inside = value above the level" in the index frame; a reflecting
  // direction matrix (det < 0) reverses that, so the order is swapped back.
  const bool flip = g.direction.determinant() < 0;
  vtkCellArray* polys = out->GetPolys();
  mesh.triangles.reserve(polys->GetNumberOfCells());
  auto it = vtk::TakeSmartPointer(polys->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    if (n != 3) continue;
    Tri t{static_cast<int32_t>(ids[0]), static_cast<int32_t>(ids[1]), static_cast<int32_t>(ids[2])};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    if (flip) std::swap(t[1], t[2]);
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) throw StageError(what + ": marching cubes produced no triangles");

  Topology topo = build_topology(mesh);
  if (!is_closed(topo))
    throw StageError(what + ": marching cubes produced an open surface (" +
                     std::to_string(count_border_edges(topo)) + " border edges)");
  if (p.largest_component) mesh = keep_largest_component(mesh, topo, left_out);
  return mesh;
}

vtkSmartPointer<vtkImageData> padded_image(const ImageGeometry& g) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(static_cast<int>(g.size[0] + 2), static_cast<int>(g.size[1] + 2),
                       static_cast<int>(g.size[2] + 2));
  image->SetOrigin(-1, -1, -1);
  image->SetSpacing(1, 1, 1);
  return image;
}

}  // namespace

TriMesh extract_surface(const MaskImage& mask, const ExtractParams& p,
                        std::vector<ComponentSize>* left_out) {
  const std::string what = "surface extraction";
  const ImageGeometry& g = mask.geometry;
  check_geometry(g, mask.voxels.size(), what);
  StageLog log(what);

  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const int64_t px = nx + 2, py = ny + 2, pz = nz + 2;
  auto scalars = vtkSmartPointer<vtkUnsignedCharArray>::New();
  scalars->SetNumberOfTuples(px * py * pz);
  uint8_t* dst = scalars->GetPointer(0);
  // One padded slice per iteration: the padding is zeroed, the inside copied as 0 / 1.
  int64_t set = 0;
#pragma omp parallel for schedule(static) reduction(+ : set)
  for (int64_t kk = 0; kk < pz; ++kk) {
    uint8_t* slice = dst + px * py * kk;
    if (kk == 0 || kk == pz - 1) {
      std::fill(slice, slice + px * py, uint8_t(0));
      continue;
    }
    std::fill(slice, slice + px, uint8_t(0));
    std::fill(slice + px * (py - 1), slice + px * py, uint8_t(0));
    for (int64_t j = 0; j < ny; ++j) {
      const uint8_t* src = mask.voxels.data() + g.index(0, j, kk - 1);
      uint8_t* row = slice + px * (j + 1);
      row[0] = row[px - 1] = 0;
      int64_t n = 0;
      for (int64_t i = 0; i < nx; ++i) {
        const uint8_t v = src[i] != 0;
        row[i + 1] = v;
        n += v;
      }
      set += n;
    }
  }
  if (set == 0) throw StageError(what + ": mask is empty (no voxel set)");

  auto image = padded_image(g);
  scalars->SetName("mask");
  image->GetPointData()->SetScalars(scalars);
  TriMesh mesh = contour_padded(image, 0.5, g, p, what, left_out);
  std::ostringstream os;
  os << set << " voxels -> " << mesh.num_vertices() << " vertices, " << mesh.num_triangles()
     << " triangles";
  log.finish(os.str());
  return mesh;
}

TriMesh extract_isosurface(const GrayImage& field, double level, const ExtractParams& p) {
  const std::string what = "isosurface extraction";
  const ImageGeometry& g = field.geometry;
  check_geometry(g, field.voxels.size(), what);
  if (!std::isfinite(level)) throw InvalidInput(what + ": level is not finite");
  StageLog log(what);

  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const int64_t px = nx + 2, py = ny + 2, pz = nz + 2;
  // u = level − value: inside (value < level) is u > 0, as for the mask, so the same
  // orientation rule applies.
  std::vector<float> u(field.voxels.size());
  double max_abs = 0;
  int64_t inside = 0;
  for (size_t i = 0; i < u.size(); ++i) {
    const double v = field.voxels[i];
    if (!std::isfinite(v)) {
      const int64_t ii = static_cast<int64_t>(i);
      throw InvalidInput(what + ": voxel (" + std::to_string(ii % nx) + ", " +
                         std::to_string(ii / nx % ny) + ", " + std::to_string(ii / nx / ny) +
                         ") has a non-finite value");
    }
    u[i] = static_cast<float>(level - v);
    max_abs = std::max(max_abs, std::abs(level - v));
    inside += u[i] > 0;
  }
  if (inside == 0)
    throw StageError(what + ": no voxel has a value below the level " + std::to_string(level));

  // A typical step of u across the level, from the x-edges that cross it.
  std::vector<float> steps;
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j) {
      const float* row = u.data() + g.index(0, j, k);
      for (int64_t i = 0; i + 1 < nx; ++i)
        if ((row[i] > 0) != (row[i + 1] > 0)) steps.push_back(std::abs(row[i + 1] - row[i]));
    }
  double typical = max_abs;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    typical = steps[steps.size() / 2];
  }
  const float delta = static_cast<float>(std::max(1e-3 * typical, 1e-7 * max_abs));
  // Values at (or within delta of) the level would put contour points on grid vertices,
  // where several edges' points coincide: nudge them off it, keeping their side
  // (exactly at the level counts as outside).
  for (float& x : u)
    if (std::abs(x) < delta) x = x > 0 ? delta : -delta;

  auto scalars = vtkSmartPointer<vtkFloatArray>::New();
  scalars->SetNumberOfTuples(px * py * pz);
  float* dst = scalars->GetPointer(0);
  const float pad = -static_cast<float>(std::max<double>(max_abs, delta));
  std::fill(dst, dst + px * py * pz, pad);
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      std::copy_n(u.data() + g.index(0, j, k), nx, dst + 1 + px * ((j + 1) + py * (k + 1)));
  u.clear();
  u.shrink_to_fit();

  auto image = padded_image(g);
  scalars->SetName("field");
  image->GetPointData()->SetScalars(scalars);
  TriMesh mesh = contour_padded(image, 0.0, g, p, what);
  log.finish(std::to_string(mesh.num_vertices()) + " vertices, " +
             std::to_string(mesh.num_triangles()) + " triangles");
  return mesh;
}

}  // namespace arbor
