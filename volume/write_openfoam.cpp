#include "volume/write_openfoam.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numeric>

#include "core/errors.h"
#include "core/log.h"
#include "volume/internal/temp_dir.h"
#include "volume/surface_names.h"

namespace fs = std::filesystem;

namespace arbor {
namespace {

std::string header(const char* cls, const char* object, const std::string& note = "",
                   const char* location = "constant/polyMesh") {
  std::string s =
      "/*--------------------------------*- C++ -*----------------------------------*\\\n"
      "  written by arbormesh\n"
      "\\*---------------------------------------------------------------------------*/\n"
      "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       ";
  s += cls;
  s += ";\n";
  if (!note.empty()) s += "    note        \"" + note + "\";\n";
  s += "    location    \"" + std::string(location) + "\";\n    object      " + object + ";\n}\n\n";
  return s;
}

class Out {
 public:
  explicit Out(const fs::path& p) : path_(p.string()), f_(std::fopen(path_.c_str(), "w")) {
    if (!f_) throw IoError(path_ + ": cannot write");
  }
  ~Out() {
    if (f_) std::fclose(f_);
  }
  void put(const std::string& s) { std::fputs(s.c_str(), f_); }
  std::FILE* get() { return f_; }
  void close() {
    const bool bad = std::ferror(f_) != 0;
    if (std::fclose(f_) != 0 || bad) {
      f_ = nullptr;
      throw IoError(path_ + ": write failed");
    }
    f_ = nullptr;
  }

 private:
  std::string path_;
  std::FILE* f_;
};

void write_labels(const fs::path& p, const char* object, const std::string& note,
                  const std::vector<int32_t>& v) {
  Out o(p);
  o.put(header("labelList", object, note));
  std::fprintf(o.get(), "%zu\n(\n", v.size());
  for (int32_t x : v) std::fprintf(o.get(), "%d\n", x);
  o.put(")\n");
  o.close();
}

}  // namespace

std::array<int32_t, 3> outward_tet_face(const TetMesh& m, int32_t t, int local) {
  const auto& k = m.tets[t];
  std::array<int32_t, 3> f{k[(local + 1) % 4], k[(local + 2) % 4], k[(local + 3) % 4]};
  const Vec3 &a = m.points[f[0]], &b = m.points[f[1]], &c = m.points[f[2]];
  if ((b - a).cross(c - a).dot(m.points[k[local]] - a) > 0) std::swap(f[1], f[2]);
  return f;
}

FoamMesh foam_mesh(const TetMesh& m, int32_t inlet_id, const std::vector<int32_t>* neighbours) {
  validate_tet_mesh(m, "openfoam");
  const std::vector<int32_t> ids = boundary_ids(m);
  check_inlet_id(ids, inlet_id, "openfoam");
  if (neighbours && neighbours->size() != 4 * m.tets.size()) neighbours = nullptr;
  std::vector<int32_t> computed;
  if (!neighbours) computed = tet_face_neighbours(m, "openfoam");
  const std::vector<int32_t>& nb = neighbours ? *neighbours : computed;
  // Internal faces by owner then neighbour: each tet t owns its faces towards higher tets.
  struct Internal {
    int32_t owner, neighbour, local;
  };
  std::vector<Internal> internal;
  internal.reserve(2 * m.tets.size());
  for (int32_t t = 0; t < static_cast<int32_t>(m.tets.size()); ++t) {
    Internal own[4];
    int n = 0;
    for (int i = 0; i < 4; ++i)
      if (nb[4 * static_cast<size_t>(t) + i] > t)
        own[n++] = {t, nb[4 * static_cast<size_t>(t) + i], i};
    std::sort(own, own + n, [](const Internal& a, const Internal& b) {
      return a.neighbour != b.neighbour ? a.neighbour < b.neighbour : a.local < b.local;
    });
    internal.insert(internal.end(), own, own + n);
  }
  FoamMesh fm;
  const size_t ni = internal.size();
  fm.faces.resize(ni);
  fm.owner.resize(ni);
  fm.neighbour.resize(ni);
#pragma omp parallel for schedule(static)
  for (size_t f = 0; f < ni; ++f) {
    fm.faces[f] = outward_tet_face(m, internal[f].owner, internal[f].local);
    fm.owner[f] = internal[f].owner;
    fm.neighbour[f] = internal[f].neighbour;
  }
  fm.faces.reserve(ni + m.boundary_faces.size());
  fm.owner.reserve(ni + m.boundary_faces.size());
  std::vector<int32_t> order(m.boundary_faces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    if (m.boundary_labels[a] != m.boundary_labels[b])
      return m.boundary_labels[a] < m.boundary_labels[b];
    return m.boundary_face_tet[a] < m.boundary_face_tet[b];
  });
  size_t next = 0;  // order is grouped by id, in the order of ids
  for (int32_t id : ids) {
    FoamMesh::Patch p;
    p.id = id;
    p.name = surface_name(id, inlet_id);
    p.type = id == 1 ? "wall" : "patch";
    p.start = static_cast<int64_t>(fm.faces.size());
    for (; next < order.size() && m.boundary_labels[order[next]] == id; ++next) {
      fm.faces.push_back(m.boundary_faces[order[next]]);  // already outward
      fm.owner.push_back(m.boundary_face_tet[order[next]]);
    }
    p.size = static_cast<int64_t>(fm.faces.size()) - p.start;
    fm.patches.push_back(p);
  }
  return fm;
}

void write_openfoam(const TetMesh& m, const std::string& dir, int32_t inlet_id,
                    const std::vector<int32_t>* neighbours) {
  StageLog log("volume: write " + dir + "/");
  const FoamMesh fm = foam_mesh(m, inlet_id, neighbours);
  detail::TempDir tmp{fs::path(dir)};
  const fs::path poly = tmp.path() / "constant" / "polyMesh", sys = tmp.path() / "system";
  ensure_directory(poly.string());
  ensure_directory(sys.string());
  const std::string note = "nPoints:" + std::to_string(m.points.size()) +
                           "  nCells:" + std::to_string(m.tets.size()) +
                           "  nFaces:" + std::to_string(fm.faces.size()) +
                           "  nInternalFaces:" + std::to_string(fm.neighbour.size());
  {
    Out o(poly / "points");
    o.put(header("vectorField", "points"));
    std::fprintf(o.get(), "%zu\n(\n", m.points.size());
    for (const Vec3& p : m.points)
      std::fprintf(o.get(), "(%.17g %.17g %.17g)\n", p.x(), p.y(), p.z());
    o.put(")\n");
    o.close();
  }
  {
    Out o(poly / "faces");
    o.put(header("faceList", "faces"));
    std::fprintf(o.get(), "%zu\n(\n", fm.faces.size());
    for (const auto& f : fm.faces) std::fprintf(o.get(), "3(%d %d %d)\n", f[0], f[1], f[2]);
    o.put(")\n");
    o.close();
  }
  write_labels(poly / "owner", "owner", note, fm.owner);
  write_labels(poly / "neighbour", "neighbour", note, fm.neighbour);
  {
    Out o(poly / "boundary");
    o.put(header("polyBoundaryMesh", "boundary"));
    std::fprintf(o.get(), "%zu\n(\n", fm.patches.size());
    for (const auto& p : fm.patches) {
      std::fprintf(o.get(), "    %s\n    {\n        type            %s;\n", p.name.c_str(),
                   p.type.c_str());
      if (p.type == "wall") std::fprintf(o.get(), "        inGroups        List<word> 1(wall);\n");
      std::fprintf(o.get(), "        nFaces          %lld;\n        startFace       %lld;\n    }\n",
                   static_cast<long long>(p.size), static_cast<long long>(p.start));
    }
    o.put(")\n");
    o.close();
  }
  {
    Out o(sys / "controlDict");
    o.put(header("dictionary", "controlDict", "", "system"));
    o.put(
        "application     simpleFoam;\nstartFrom       startTime;\nstartTime       0;\n"
        "stopAt          endTime;\nendTime         1;\ndeltaT          1;\n"
        "writeControl    timeStep;\nwriteInterval   1;\npurgeWrite      0;\n"
        "writeFormat     ascii;\nwritePrecision  12;\nwriteCompression off;\n"
        "timeFormat      general;\ntimePrecision   6;\nrunTimeModifiable true;\n");
    o.close();
  }
  {
    Out o(sys / "fvSchemes");
    o.put(header("dictionary", "fvSchemes", "", "system"));
    o.put(
        "ddtSchemes\n{\n    default         steadyState;\n}\n"
        "gradSchemes\n{\n    default         Gauss linear;\n}\n"
        "divSchemes\n{\n    default         none;\n    div(phi,U)      bounded Gauss linearUpwind "
        "grad(U);\n"
        "    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n"
        "laplacianSchemes\n{\n    default         Gauss linear corrected;\n}\n"
        "interpolationSchemes\n{\n    default         linear;\n}\n"
        "snGradSchemes\n{\n    default         corrected;\n}\n");
    o.close();
  }
  {
    Out o(sys / "fvSolution");
    o.put(header("dictionary", "fvSolution", "", "system"));
    o.put(
        "solvers\n{\n    p\n    {\n        solver          GAMG;\n        smoother        "
        "GaussSeidel;\n"
        "        tolerance       1e-06;\n        relTol          0.1;\n    }\n"
        "    U\n    {\n        solver          smoothSolver;\n        smoother        "
        "symGaussSeidel;\n"
        "        tolerance       1e-06;\n        relTol          0.1;\n    }\n}\n"
        "SIMPLE\n{\n    nNonOrthogonalCorrectors 0;\n    consistent      yes;\n}\n"
        "relaxationFactors\n{\n    equations\n    {\n        U               0.9;\n    }\n}\n");
    o.close();
  }
  tmp.commit(fs::path(dir));
  log.finish(std::to_string(m.tets.size()) + " cells, " + std::to_string(fm.faces.size()) +
             " faces, " + std::to_string(fm.patches.size()) + " patches");
}

}  // namespace arbor
