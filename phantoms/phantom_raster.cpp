// The rasterisers of the phantom tree: the image geometry around it, mask, CT-like
// grayscale, signed distance field and the volume integral, all through a coarse grid of
// piece lists.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "phantoms/phantom.h"
#include "phantoms/phantom_detail.h"

namespace arbor {
using namespace phantom_detail;
namespace {

// ---------------------------------------------------------------------------------------
// Coarse uniform grid of piece lists (CSR): a piece is listed in every cell that its box,
// grown by `band`, touches; so every piece nearer than `band` to a point is in its cell.
struct PieceGrid {
  Vec lo = Vec::Zero();
  double cell = 1.0;
  int64_t n[3] = {1, 1, 1};
  std::vector<int64_t> start;  // n0·n1·n2 + 1
  std::vector<int32_t> items;
  double band = 0.0;

  int64_t cell_of(const Vec& p) const {
    int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor((p[a] - lo[a]) / cell);
      if (!(f >= 0.0) || f >= static_cast<double>(n[a])) return -1;
      c[a] = static_cast<int64_t>(f);
    }
    return c[0] + n[0] * (c[1] + n[1] * c[2]);
  }
};

PieceGrid build_grid(const std::vector<Piece>& pieces, double band) {
  PieceGrid g;
  g.band = band;
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : pieces) {
    Vec a, b;
    piece_box(c, a, b);
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  if (pieces.empty()) lo = hi = Vec::Zero();
  lo.array() -= band;
  hi.array() += band;
  const Vec ext = (hi - lo).cwiseMax(1e-9);
  // About 64 cells along the longest side, and cells no smaller than the band.
  g.cell = std::max(ext.maxCoeff() / 64.0, band);
  for (int a = 0; a < 3; ++a)
    g.n[a] = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(ext[a] / g.cell)));
  g.lo = lo;
  const int64_t cells = g.n[0] * g.n[1] * g.n[2];
  g.start.assign(static_cast<size_t>(cells + 1), 0);
  auto range = [&](const Piece& c, int64_t r0[3], int64_t r1[3]) {
    Vec a, b;
    piece_box(c, a, b);
    for (int k = 0; k < 3; ++k) {
      r0[k] = std::clamp<int64_t>(
          static_cast<int64_t>(std::floor((a[k] - band - g.lo[k]) / g.cell)), 0, g.n[k] - 1);
      r1[k] = std::clamp<int64_t>(
          static_cast<int64_t>(std::floor((b[k] + band - g.lo[k]) / g.cell)), 0, g.n[k] - 1);
    }
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int64_t> fill;
    if (pass == 1) {
      for (int64_t i = 0; i < cells; ++i) g.start[i + 1] += g.start[i];
      g.items.resize(static_cast<size_t>(g.start[cells]));
      fill.assign(g.start.begin(), g.start.end() - 1);
    }
    for (size_t pi = 0; pi < pieces.size(); ++pi) {
      int64_t r0[3], r1[3];
      range(pieces[pi], r0, r1);
      for (int64_t z = r0[2]; z <= r1[2]; ++z)
        for (int64_t y = r0[1]; y <= r1[1]; ++y)
          for (int64_t x = r0[0]; x <= r1[0]; ++x) {
            const int64_t id = x + g.n[0] * (y + g.n[1] * z);
            if (pass == 0)
              ++g.start[id + 1];
            else
              g.items[static_cast<size_t>(fill[id]++)] = static_cast<int32_t>(pi);
          }
    }
  }
  return g;
}

// Signed distance through the grid; `band` where no piece is listed.
double grid_distance(const PieceGrid& g, const std::vector<Piece>& pieces, double blend,
                     const Vec& p) {
  const int64_t c = g.cell_of(p);
  if (c < 0) return g.band;
  const int64_t b = g.start[c], e = g.start[c + 1];
  if (b == e) return g.band;
  TwoNearest nn;
  for (int64_t i = b; i < e; ++i) {
    const Piece& pc = pieces[g.items[i]];
    nn.add(pc, piece_distance(pc, p));
  }
  return std::min(nn.value(blend), g.band);
}

void check_geometry(const ImageGeometry& g, const char* who) {
  for (int a = 0; a < 3; ++a) {
    if (g.size[a] <= 0) throw InvalidInput(std::string(who) + ": empty image geometry");
    if (!(g.spacing[a] > 0)) throw InvalidInput(std::string(who) + ": spacing must be positive");
  }
}

// Calls f(voxel index, world point) for every voxel, z slices in parallel.
template <class F>
void for_each_voxel(const ImageGeometry& g, F&& f) {
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const Eigen::Matrix3d m = g.direction * g.spacing.asDiagonal();
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t k = 0; k < nz; ++k) {
    for (int64_t j = 0; j < ny; ++j) {
      const Vec row =
          g.origin + m.col(1) * static_cast<double>(j) + m.col(2) * static_cast<double>(k);
      const int64_t base = nx * (j + ny * k);
      for (int64_t i = 0; i < nx; ++i) f(base + i, Vec(row + m.col(0) * static_cast<double>(i)));
    }
  }
}

}  // namespace

MaskImage rasterize_mask(const PhantomTree& tree, const ImageGeometry& g) {
  check_geometry(g, "rasterize_mask");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const PieceGrid grid = build_grid(pieces, std::max(tree.blend_radius, 1e-9));
  MaskImage m;
  m.geometry = g;
  m.voxels.assign(static_cast<size_t>(g.num_voxels()), 0);
  for_each_voxel(g, [&](int64_t idx, const Vec& p) {
    m.voxels[static_cast<size_t>(idx)] =
        grid_distance(grid, pieces, tree.blend_radius, p) < 0.0 ? 1 : 0;
  });
  return m;
}

GrayImage signed_distance_field(const PhantomTree& tree, const ImageGeometry& g) {
  check_geometry(g, "signed_distance_field");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const double band = 4.0 * g.spacing.maxCoeff() + tree.blend_radius;
  const PieceGrid grid = build_grid(pieces, band);
  GrayImage out;
  out.geometry = g;
  out.voxels.assign(static_cast<size_t>(g.num_voxels()), static_cast<float>(band));
  for_each_voxel(g, [&](int64_t idx, const Vec& p) {
    out.voxels[static_cast<size_t>(idx)] =
        static_cast<float>(grid_distance(grid, pieces, tree.blend_radius, p));
  });
  return out;
}

namespace {

// Separable Gaussian blur along one axis, in place, replicate at the borders. Along y and
// z whole rows of x are combined at once (a plane is copied first), so memory is read in
// contiguous rows.
void blur_axis(GrayImage& img, int axis, double sigma_vox) {
  if (sigma_vox < 0.05) return;
  const int R = static_cast<int>(std::ceil(3.0 * sigma_vox));
  std::vector<float> w(2 * R + 1);
  double sum = 0;
  for (int i = -R; i <= R; ++i) sum += std::exp(-0.5 * i * i / (sigma_vox * sigma_vox));
  for (int i = -R; i <= R; ++i)
    w[i + R] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox)) / sum);
  const int64_t nx = img.geometry.size[0], ny = img.geometry.size[1], nz = img.geometry.size[2];
  float* v = img.voxels.data();
  if (axis == 0) {
#pragma omp parallel
    {
      std::vector<float> line(static_cast<size_t>(nx));
#pragma omp for schedule(static)
      for (int64_t l = 0; l < ny * nz; ++l) {
        float* row = v + l * nx;
        std::copy(row, row + nx, line.begin());
        for (int64_t i = 0; i < nx; ++i) {
          float acc = 0;
          for (int o = -R; o <= R; ++o)
            acc += w[o + R] * line[std::clamp<int64_t>(i + o, 0, nx - 1)];
          row[i] = acc;
        }
      }
    }
    return;
  }
  // Rows (length nx) indexed by m along `axis`, for each index of the remaining axis.
  const int64_t n = axis == 1 ? ny : nz;
  const int64_t outer = axis == 1 ? nz : ny;
  const int64_t row_stride = axis == 1 ? nx : nx * ny;
  const int64_t outer_stride = axis == 1 ? nx * ny : nx;
#pragma omp parallel
  {
    std::vector<float> plane(static_cast<size_t>(n * nx));
#pragma omp for schedule(static)
    for (int64_t q = 0; q < outer; ++q) {
      float* base = v + q * outer_stride;
      for (int64_t m = 0; m < n; ++m)
        std::copy(base + m * row_stride, base + m * row_stride + nx, plane.begin() + m * nx);
      for (int64_t m = 0; m < n; ++m) {
        float* out = base + m * row_stride;
        std::fill(out, out + nx, 0.0f);
        for (int o = -R; o <= R; ++o) {
          const float* src = plane.data() + std::clamp<int64_t>(m + o, 0, n - 1) * nx;
          const float wo = w[o + R];
          for (int64_t i = 0; i < nx; ++i) out[i] += wo * src[i];
        }
      }
    }
  }
}

}  // namespace

GrayImage rasterize_gray(const PhantomTree& tree, const ImageGeometry& g, const PhantomParams& p) {
  check_geometry(g, "rasterize_gray");
  if (!(p.noise_sigma >= 0) || !(p.blur_sigma_mm >= 0))
    throw InvalidInput("rasterize_gray: noise_sigma and blur_sigma_mm must be ≥ 0");
  const std::vector<Piece> pieces = tree_pieces(tree);
  const double h = std::cbrt(g.spacing.prod());
  const PieceGrid grid = build_grid(pieces, std::max(h, tree.blend_radius) + tree.blend_radius);
  GrayImage img;
  img.geometry = g;
  img.voxels.assign(static_cast<size_t>(g.num_voxels()), static_cast<float>(p.background));
  const double fg = p.foreground, bg = p.background;
  for_each_voxel(g, [&](int64_t idx, const Vec& x) {
    const double d = grid_distance(grid, pieces, tree.blend_radius, x);
    const double cover = std::clamp(0.5 - d / h, 0.0, 1.0);
    img.voxels[static_cast<size_t>(idx)] = static_cast<float>(bg + (fg - bg) * cover);
  });
  if (p.blur_sigma_mm > 0)
    for (int a = 0; a < 3; ++a) blur_axis(img, a, p.blur_sigma_mm / g.spacing[a]);
  if (p.noise_sigma > 0) {
    const uint64_t key =
        mix64(static_cast<uint64_t>(p.seed) * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL);
    const int64_t n = g.num_voxels();
    const int64_t pairs = (n + 1) / 2;
#pragma omp parallel for schedule(static)
    for (int64_t m = 0; m < pairs; ++m) {
      // Counter-based: the noise of voxels 2m and 2m+1 depends only on (seed, m); one
      // Box-Muller draw gives both.
      const uint64_t h1 = mix64(key ^ (2 * static_cast<uint64_t>(m) + 1) * 0x9E3779B97F4A7C15ULL);
      const uint64_t h2 = mix64(h1 + 0x632BE59BD9B4E019ULL);
      const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
      const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
      const double rad = p.noise_sigma * std::sqrt(-2.0 * std::log(u1));
      const double ang = 2.0 * kPi * u2;
      img.voxels[static_cast<size_t>(2 * m)] += static_cast<float>(rad * std::cos(ang));
      if (2 * m + 1 < n)
        img.voxels[static_cast<size_t>(2 * m + 1)] += static_cast<float>(rad * std::sin(ang));
    }
  }
  return img;
}

double phantom_volume(const PhantomTree& tree, double spacing) {
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw InvalidInput("phantom_volume: spacing " + num(spacing) + " must be positive");
  const std::vector<Piece> pieces = tree_pieces(tree);
  if (pieces.empty()) return 0.0;
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : pieces) {
    Vec a, b;
    solid_box(c, a, b);
    if ((a.array() <= b.array()).all()) lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  ImageGeometry g;
  g.spacing = Vec::Constant(spacing);
  g.origin = lo.array() - 2.0 * spacing;
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    g.size[a] = static_cast<int64_t>(std::ceil((hi[a] - lo[a]) / spacing)) + 5;
    total *= static_cast<double>(g.size[a]);
  }
  if (total > 2147483647.0)
    throw InvalidInput("phantom_volume: spacing " + num(spacing) + " needs " + num(total) +
                       " samples (more than 2^31)");
  const PieceGrid grid = build_grid(pieces, spacing + tree.blend_radius);
  std::vector<double> slice(static_cast<size_t>(g.size[2]), 0.0);
  const int64_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t k = 0; k < nz; ++k) {
    double acc = 0;
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i) {
        const Vec x = g.origin + spacing * Vec(static_cast<double>(i), static_cast<double>(j),
                                               static_cast<double>(k));
        const double d = grid_distance(grid, pieces, tree.blend_radius, x);
        acc += std::clamp(0.5 - d / spacing, 0.0, 1.0);
      }
    slice[static_cast<size_t>(k)] = acc;
  }
  double sum = 0;
  for (double v : slice) sum += v;  // fixed order: deterministic for any thread count
  return sum * spacing * spacing * spacing;
}

ImageGeometry phantom_geometry(const PhantomTree& tree, double spacing, int pad_voxels,
                               const Eigen::Matrix3d& direction) {
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw InvalidInput("phantom_geometry: spacing " + num(spacing) + " must be positive");
  return phantom_geometry(tree, Vec::Constant(spacing), pad_voxels, direction);
}

ImageGeometry phantom_geometry(const PhantomTree& tree, const Eigen::Vector3d& spacing,
                               int pad_voxels, const Eigen::Matrix3d& direction) {
  static const char* axis_name[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]))
      throw InvalidInput(std::string("phantom_geometry: spacing along ") + axis_name[a] + " = " +
                         num(spacing[a]) + " must be positive");
  const std::string spacing_text =
      spacing[0] == spacing[1] && spacing[1] == spacing[2]
          ? num(spacing[0])
          : num(spacing[0]) + "," + num(spacing[1]) + "," + num(spacing[2]);
  if (pad_voxels < 0)
    throw InvalidInput("phantom_geometry: pad_voxels " + std::to_string(pad_voxels) +
                       " must be ≥ 0");
  if ((direction.transpose() * direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
      1e-9)
    throw InvalidInput("phantom_geometry: the direction matrix is not orthonormal");
  if (tree.segments.empty()) throw InvalidInput("phantom_geometry: the tree has no segment");
  const Eigen::Matrix3d dt = direction.transpose();
  // Box in the grid frame: spheres are rotation invariant, so a piece's box there is the
  // box of its rotated end points grown by the radii (flat ends: see clipped_piece_box).
  Vec lo = Vec::Constant(kInf), hi = Vec::Constant(-kInf);
  for (const Piece& c : tree_pieces(tree)) {
    if (c.nclip > 0) {
      Vec l, h;
      clipped_piece_box(c, dt, l, h);
      if ((l.array() <= h.array()).all()) lo = lo.cwiseMin(l), hi = hi.cwiseMax(h);
      continue;
    }
    const Vec a = dt * c.a, b = dt * c.b;
    lo = lo.cwiseMin((a.array() - c.ra).min(b.array() - c.rb).matrix());
    hi = hi.cwiseMax((a.array() + c.ra).max(b.array() + c.rb).matrix());
  }
  ImageGeometry g;
  g.spacing = spacing;
  g.direction = direction;
  Vec origin_f, last_f;
  for (int a = 0; a < 3; ++a)
    origin_f[a] = lo[a] - pad_voxels * spacing[a], last_f[a] = hi[a] + pad_voxels * spacing[a];
  // A flat face orthogonal to a grid axis lies halfway between two layers of voxel centres
  // (on a layer, the mask would drop it: d = 0 there is outside). The first such face in
  // segment order sets its axis; a border cut keeps its own.
  bool aligned[3] = {false, false, false};
  for (const PhantomSegment& s : tree.segments) {
    for (int end = 0; end < 2; ++end) {
      if (!(end == 0 ? s.flat_start : s.flat_end)) continue;
      const Vec q = dt * (end == 0 ? s.axis.front() : s.axis.back());
      const Vec n = dt * (end == 0 ? Vec((s.axis[0] - s.axis[1]).normalized()) : end_direction(s));
      for (int a = 0; a < 3; ++a) {
        if (aligned[a] || std::abs(std::abs(n[a]) - 1.0) >= 1e-9) continue;
        if (tree.border_cut && std::abs(std::abs((dt * tree.border_normal)[a]) - 1.0) < 1e-9)
          continue;
        aligned[a] = true;
        const double u = (q[a] - origin_f[a]) / spacing[a] - 0.5;
        origin_f[a] -= (u - std::floor(u)) * spacing[a];
      }
    }
  }
  if (tree.border_cut) {
    const Vec nf = dt * tree.border_normal;
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(nf[a]) - 1.0) < 1e-9) axis = a;
    if (axis < 0)
      throw InvalidInput(
          "phantom_geometry: the border cut plane is not perpendicular to a grid axis");
    const double c = (dt * tree.border_point)[axis];
    if (nf[axis] > 0)
      last_f[axis] = c - 0.5 * spacing[axis];
    else
      origin_f[axis] = c + 0.5 * spacing[axis];
  }
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    g.size[a] = std::max<int64_t>(
        1, static_cast<int64_t>(std::floor((last_f[a] - origin_f[a]) / spacing[a] + 1e-9)) + 1);
    total *= static_cast<double>(g.size[a]);
  }
  if (tree.border_cut) {
    // Keep the border side exact: move the origin so the last (or first) centre sits on it.
    const Vec nf = dt * tree.border_normal;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(nf[a]) - 1.0) < 1e-9 && nf[a] > 0)
        origin_f[a] = last_f[a] - (g.size[a] - 1) * spacing[a];
  }
  if (total > 2147483647.0)
    throw InvalidInput("phantom_geometry: spacing " + spacing_text + " gives " + num(total) +
                       " voxels (more than 2^31)");
  g.origin = direction * origin_f;
  return g;
}

Eigen::Vector3d phantom_spacing(const PhantomParams& p) {
  if (p.spacing_xyz != Vec::Zero()) return p.spacing_xyz;
  return Vec::Constant(p.spacing);
}

}  // namespace arbor
