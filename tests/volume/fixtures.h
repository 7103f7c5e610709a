// Labelled closed surfaces whose volumes and cap areas are known in closed form.
#pragma once

#include <cmath>

#include "core/shapes.h"
#include "core/tri_mesh.h"
#include "volume/tet_mesh.h"

namespace arbor::test {

/// Area of the regular n-gon inscribed in a circle of radius r.
inline double polygon_area(double r, int n) { return 0.5 * n * r * r * std::sin(2.0 * M_PI / n); }

/// Volume of make_capped_cylinder: each layer between two rings is a prismatoid with two
/// regular n-gons (area A) and a regular 2n-gon of radius r·cos(π/2n) halfway, so
/// V = L/6 · (2A + 4·n·r²cos²(π/2n)·sin(π/n)) exactly.
inline double capped_cylinder_volume(double r, double length, int n) {
  const double rho = r * std::cos(M_PI / (2.0 * n));
  return length / 6.0 * (2.0 * polygon_area(r, n) + 4.0 * n * rho * rho * std::sin(M_PI / n));
}

/// Triangulates the disc bounded by `rim` (n points at angles 2π(j + rim_phase)/n, radius
/// r, height z, 0 ≤ rim_phase < 1)
/// with concentric rings of decreasing point count and a centre vertex; `up` orients
/// the triangles counter-clockwise seen from +z. Appends to m with label `label`.
inline void add_disc(TriMesh& m, const std::vector<int32_t>& rim, double r, double z, bool up,
                     int32_t label, double rim_phase = 0.0) {
  const int n = static_cast<int>(rim.size());
  const double h = 2.0 * M_PI * r / n;
  const int rings = std::max(1, static_cast<int>(std::lround(r / h)));
  auto emit = [&](int32_t a, int32_t b, int32_t c) {
    if (up)
      m.triangles.push_back({a, b, c});
    else
      m.triangles.push_back({a, c, b});
    m.face_labels.push_back(label);
  };
  // Ring k (1..rings) radius r·k/rings with about n·k/rings points; the last is the rim.
  std::vector<int32_t> inner;
  const int32_t centre = static_cast<int32_t>(m.points.size());
  m.points.push_back(Vec3(0, 0, z));
  inner.push_back(centre);
  for (int k = 1; k <= rings; ++k) {
    std::vector<int32_t> outer;
    if (k == rings) {
      outer = rim;
    } else {
      const int cnt = std::max(6, static_cast<int>(std::lround(double(n) * k / rings)));
      const double rk = r * k / rings;
      for (int j = 0; j < cnt; ++j) {
        const double phi = 2.0 * M_PI * j / cnt;
        outer.push_back(static_cast<int32_t>(m.points.size()));
        m.points.push_back(Vec3(rk * std::cos(phi), rk * std::sin(phi), z));
      }
    }
    const int b = static_cast<int>(outer.size());
    if (inner.size() == 1) {
      for (int j = 0; j < b; ++j) emit(inner[0], outer[j], outer[(j + 1) % b]);
    } else {
      const int a = static_cast<int>(inner.size());
      int i = 0, j = 0;
      while (i < a || j < b) {
        const double next_in = double(i + 1) / a, next_out = (j + 1 + rim_phase) / b;
        if (j < b && (i >= a || next_out <= next_in)) {
          emit(inner[i % a], outer[j % b], outer[(j + 1) % b]);
          ++j;
        } else {
          emit(inner[i % a], outer[j % b], inner[(i + 1) % a]);
          ++i;
        }
      }
    }
    inner = outer;
  }
}

/// Cylinder x² + y² = r², 0 ≤ z ≤ length, with flat caps: wall 1, z = 0 cap 2,
/// z = length cap 3. Ring i of the wall is turned by half a step when i is odd, so the
/// wall triangles are nearly equilateral when length/n_along ≈ (√3/2)·2πr/n_around.
/// Volume capped_cylinder_volume(r, length, n_around).
inline TriMesh make_capped_cylinder(double r, double length, int n_around, int n_along) {
  TriMesh m;
  for (int i = 0; i <= n_along; ++i)
    for (int j = 0; j < n_around; ++j) {
      const double phi = 2.0 * M_PI * (j + 0.5 * (i % 2)) / n_around;
      m.points.push_back(Vec3(r * std::cos(phi), r * std::sin(phi), length * i / n_along));
    }
  auto id = [n_around](int i, int j) { return i * n_around + (j % n_around); };
  for (int i = 0; i < n_along; ++i)
    for (int j = 0; j < n_around; ++j) {
      if (i % 2 == 0) {  // ring i+1 is half a step ahead
        m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
        m.triangles.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
      } else {  // ring i is half a step ahead
        m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      }
    }
  m.face_labels.assign(m.triangles.size(), 1);
  std::vector<int32_t> bottom, top;
  for (int j = 0; j < n_around; ++j) {
    bottom.push_back(id(0, j));
    top.push_back(id(n_along, j));
  }
  add_disc(m, bottom, r, 0.0, false, 2);
  add_disc(m, top, r, length, true, 3, 0.5 * (n_along % 2));
  return m;
}

/// make_capsule_flat_end with the z = 0 disc labelled 2, the rest 1.
inline TriMesh make_labelled_flat_capsule(double r, double length, int n_around) {
  TriMesh m = make_capsule_flat_end(r, length, n_around);
  m.face_labels.assign(m.triangles.size(), 1);
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    bool flat = true;
    for (int32_t v : m.triangles[t]) flat = flat && std::abs(m.points[v].z()) < 1e-12;
    if (flat) m.face_labels[t] = 2;
  }
  return m;
}

/// Box [0,a]×[0,b]×[0,c] + offset with (nx, ny, nz) cells, outward. Labels: x = 0 → 2,
/// x = a → 3, z = c → 4, the other three sides → 1.
inline TriMesh make_labelled_box(double a, double b, double c, int nx, int ny, int nz,
                                 const Vec3& offset = Vec3::Zero()) {
  TriMesh m;
  const int n[3] = {nx, ny, nz};
  const double len[3] = {a, b, c};
  std::vector<int32_t> id(static_cast<size_t>((nx + 1) * (ny + 1) * (nz + 1)), -1);
  auto vertex = [&](int i, int j, int k) {
    int32_t& v = id[static_cast<size_t>(i + (nx + 1) * (j + (ny + 1) * k))];
    if (v < 0) {
      v = static_cast<int32_t>(m.points.size());
      m.points.push_back(offset + Vec3(a * i / nx, b * j / ny, c * k / nz));
    }
    return v;
  };
  for (int d = 0; d < 3; ++d)
    for (int s = 0; s < 2; ++s) {
      const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;  // e1 × e2 = +d
      int32_t label = 1;
      if (d == 0) label = s == 0 ? 2 : 3;
      if (d == 2 && s == 1) label = 4;
      for (int u = 0; u < n[e1]; ++u)
        for (int w = 0; w < n[e2]; ++w) {
          int32_t q[4];
          const int du[4] = {0, 1, 1, 0}, dw[4] = {0, 0, 1, 1};
          for (int c4 = 0; c4 < 4; ++c4) {
            int ijk[3];
            ijk[d] = s * n[d];
            ijk[e1] = u + du[c4];
            ijk[e2] = w + dw[c4];
            q[c4] = vertex(ijk[0], ijk[1], ijk[2]);
          }
          if (s == 1) {
            m.triangles.push_back({q[0], q[1], q[2]});
            m.triangles.push_back({q[0], q[2], q[3]});
          } else {
            m.triangles.push_back({q[0], q[2], q[1]});
            m.triangles.push_back({q[0], q[3], q[2]});
          }
          m.face_labels.push_back(label);
          m.face_labels.push_back(label);
        }
      (void)len;
    }
  return m;
}

/// Both meshes in one (vertices of b renumbered after a's).
inline TriMesh merge(const TriMesh& a, const TriMesh& b) {
  TriMesh m = a;
  const int32_t off = a.num_vertices();
  m.points.insert(m.points.end(), b.points.begin(), b.points.end());
  for (const Tri& t : b.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  m.face_labels.insert(m.face_labels.end(), b.face_labels.begin(), b.face_labels.end());
  return m;
}

}  // namespace arbor::test
