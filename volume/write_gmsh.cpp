#include "volume/write_gmsh.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <numeric>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "volume/surface_names.h"

namespace arbor {
namespace {

// Appends printf-formatted text to a string buffer (much faster than iostream
// formatting for millions of numbers).
template <class... A>
void put(std::string& s, const char* f, A... a) {
  char buf[256];
  const int n = std::snprintf(buf, sizeof buf, f, a...);
  s.append(buf, static_cast<size_t>(std::max(0, std::min<int>(n, sizeof buf - 1))));
}

// Appends the integers separated by spaces and a newline, as printf's %lld would.
void put_ints(std::string& s, std::initializer_list<long long> v) {
  char buf[24 * 8];
  char* p = buf;
  for (long long x : v) {
    if (p != buf) *p++ = ' ';
    p = std::to_chars(p, buf + sizeof buf, x).ptr;
  }
  *p++ = '\n';
  s.append(buf, p);
}

// Appends x, y and z as printf's "%.17g %.17g %.17g\n" would (std::to_chars with a
// precision is specified as printf with that precision, and is faster).
void put_xyz(std::string& s, const Vec3& v) {
  char buf[3 * 32];
  char* p = buf;
  for (int i = 0; i < 3; ++i) {
    if (i > 0) *p++ = ' ';
    p = std::to_chars(p, buf + sizeof buf, v[i], std::chars_format::general, 17).ptr;
  }
  *p++ = '\n';
  s.append(buf, p);
}

void flush(std::string& s, std::ofstream& out, bool force = false) {
  if (s.size() > (1u << 20) || force) {
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
    s.clear();
  }
}

}  // namespace

int32_t gmsh_fluid_tag(const TetMesh& m) {
  int32_t mx = 0;
  for (int32_t id : m.boundary_labels) mx = std::max(mx, id);
  return mx + 1;
}

void write_gmsh(const TetMesh& m, const std::string& path, int32_t inlet_id) {
  validate_tet_mesh(m, path);
  const std::vector<int32_t> ids = boundary_ids(m);
  check_inlet_id(ids, inlet_id, path);
  StageLog log("volume: write " + path);
  const int32_t fluid = gmsh_fluid_tag(m);
  const int64_t nt = m.num_tets(), nf = m.num_boundary_faces(), np = m.num_points();

  // Faces grouped by id (stable, so each group keeps TetGen's order).
  std::vector<int64_t> order(static_cast<size_t>(nf));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) {
    return m.boundary_labels[a] < m.boundary_labels[b];
  });
  std::vector<BoundingBox> boxes(ids.size());
  std::vector<int64_t> counts(ids.size(), 0);
  for (int64_t f = 0; f < nf; ++f) {
    const size_t g = static_cast<size_t>(
        std::lower_bound(ids.begin(), ids.end(), m.boundary_labels[f]) - ids.begin());
    counts[g]++;
    for (int32_t v : m.boundary_faces[f]) boxes[g].extend(m.points[v]);
  }
  BoundingBox all;
  for (const Vec3& p : m.points) all.extend(p);

  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) throw IoError(path + ": cannot open for writing");
    std::string s;
    s += "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    s += "$PhysicalNames\n";
    put(s, "%zu\n", ids.size() + 1);
    for (int32_t id : ids) put(s, "2 %d \"%s\"\n", id, surface_name(id, inlet_id).c_str());
    put(s, "3 %d \"fluid\"\n", fluid);
    s += "$EndPhysicalNames\n";

    s += "$Entities\n";
    put(s, "0 0 %zu 1\n", ids.size());
    for (size_t g = 0; g < ids.size(); ++g) {
      const BoundingBox& b = boxes[g];
      put(s, "%d %.17g %.17g %.17g %.17g %.17g %.17g 1 %d 0\n", ids[g], b.min.x(), b.min.y(),
          b.min.z(), b.max.x(), b.max.y(), b.max.z(), ids[g]);
    }
    put(s, "1 %.17g %.17g %.17g %.17g %.17g %.17g 1 %d %zu", all.min.x(), all.min.y(), all.min.z(),
        all.max.x(), all.max.y(), all.max.z(), fluid, ids.size());
    for (int32_t id : ids) put(s, " %d", id);
    s += "\n$EndEntities\n";

    s += "$Nodes\n";
    put(s, "1 %lld 1 %lld\n", static_cast<long long>(np), static_cast<long long>(np));
    put(s, "3 1 0 %lld\n", static_cast<long long>(np));
    for (int64_t v = 0; v < np; ++v) {
      put_ints(s, {static_cast<long long>(v + 1)});
      flush(s, f);
    }
    for (int64_t v = 0; v < np; ++v) {
      put_xyz(s, m.points[v]);
      flush(s, f);
    }
    s += "$EndNodes\n";

    s += "$Elements\n";
    put(s, "%zu %lld 1 %lld\n", ids.size() + 1, static_cast<long long>(nt + nf),
        static_cast<long long>(nt + nf));
    put(s, "3 1 4 %lld\n", static_cast<long long>(nt));
    for (int64_t t = 0; t < nt; ++t) {
      const auto& k = m.tets[t];
      put_ints(s, {static_cast<long long>(t + 1), k[0] + 1LL, k[1] + 1LL, k[2] + 1LL, k[3] + 1LL});
      flush(s, f);
    }
    int64_t tag = nt + 1, next = 0;
    for (size_t g = 0; g < ids.size(); ++g) {
      put(s, "2 %d 2 %lld\n", ids[g], static_cast<long long>(counts[g]));
      for (int64_t i = 0; i < counts[g]; ++i, ++next) {
        const Tri& tri = m.boundary_faces[order[next]];
        put_ints(s, {static_cast<long long>(tag++), tri[0] + 1LL, tri[1] + 1LL, tri[2] + 1LL});
        flush(s, f);
      }
    }
    s += "$EndElements\n";
    flush(s, f, true);
    f.close();
    if (!f) throw IoError(path + ": write failed");
  }
  out.commit();
  log.finish(std::to_string(nt) + " tets, " + std::to_string(nf) + " triangles, " +
             std::to_string(ids.size()) + " surface groups");
}

}  // namespace arbor
