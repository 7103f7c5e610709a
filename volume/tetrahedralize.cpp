#include "volume/tetrahedralize.h"

#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "volume/internal/tetgen_terminate.h"

namespace arbor {
namespace {

const char* kWhat = "volume input";

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string at(const Vec3& p) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

// TetGen prints its report and its error explanations with printf. Our rule is that
// nothing goes to stdout, and the explanation belongs in the StageError message, so
// file descriptor 1 points at a pipe while TetGen runs; a reader thread collects the text
// and hands each complete line to `on_line` as it arrives (progress during long runs).
class StdoutPipe {
 public:
  explicit StdoutPipe(std::function<void(const std::string&)> on_line)
      : on_line_(std::move(on_line)) {
    std::fflush(stdout);
    int fds[2];
    if (::pipe(fds) != 0) return;  // without a pipe TetGen prints to stdout; meshing still works
    saved_ = ::dup(1);
    if (saved_ < 0 || ::dup2(fds[1], 1) < 0) {
      if (saved_ >= 0) ::close(saved_);
      saved_ = -1;
      ::close(fds[0]);
      ::close(fds[1]);
      return;
    }
    ::close(fds[1]);
    read_fd_ = fds[0];
    // Line buffering, so each printf line reaches the reader when TetGen prints it.
    std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
    reader_ = std::thread([this] {
      char buf[4096];
      std::string line;
      for (;;) {
        const ssize_t n = ::read(read_fd_, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        text_.append(buf, static_cast<size_t>(n));
        for (ssize_t i = 0; i < n; ++i) {
          if (buf[i] == '\n') {
            if (on_line_) on_line_(line);
            line.clear();
          } else {
            line.push_back(buf[i]);
          }
        }
      }
      if (!line.empty() && on_line_) on_line_(line);
    });
  }
  ~StdoutPipe() { restore(); }
  StdoutPipe(const StdoutPipe&) = delete;
  StdoutPipe& operator=(const StdoutPipe&) = delete;

  /// Restores stdout and returns everything TetGen printed.
  std::string restore() {
    if (saved_ >= 0) {
      std::fflush(stdout);
      ::dup2(saved_, 1);  // closes the pipe's last write end: the reader sees end of file
      ::close(saved_);
      saved_ = -1;
      if (reader_.joinable()) reader_.join();
      ::close(read_fd_);
      std::setvbuf(stdout, nullptr, ::isatty(1) ? _IOLBF : _IOFBF, BUFSIZ);
    }
    return text_;
  }

 private:
  std::function<void(const std::string&)> on_line_;
  int saved_ = -1, read_fd_ = -1;
  std::thread reader_;
  std::string text_;
};

// TetGen 1.5's timing lines ("Delaunay seconds:  0.51") and the phase each one ends.
struct Phase {
  const char* key;
  const char* name;
};
const Phase kPhases[] = {{"Delaunay seconds:", "Delaunay tetrahedralization"},
                         {"Surface mesh seconds:", "surface mesh"},
                         {"Segment recovery seconds:", "boundary recovery (segments)"},
                         {"Facet recovery seconds:", "boundary recovery (facets)"},
                         {"Exterior tets removal seconds:", "exterior removal"},
                         {"Delaunay recovery seconds:", "Delaunay recovery"},
                         {"Refinement seconds:", "refinement"},
                         {"Optimization seconds:", "optimisation"}};

// The last non-empty lines TetGen printed (its explanation of a failure).
std::string last_lines(const std::string& text, int count) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
    size_t b = line.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    lines.push_back(line.substr(b));
  }
  std::string out;
  const int first = std::max(0, static_cast<int>(lines.size()) - count);
  for (int i = first; i < static_cast<int>(lines.size()); ++i) {
    if (!out.empty()) out += " ";
    out += lines[i];
  }
  return out;
}

std::string tetgen_cause(int code) {
  switch (code) {
    case 1:
      return "out of memory";
    case 2:
      return "internal error";
    case 3:
      return "it found a self-intersection of the surface";
    case 4:
      return "an input feature is smaller than its tolerance (very small feature size)";
    case 5:
      return "two input facets are nearly coincident";
    case 10:
      return "it rejected the input";
    default:
      return "error code " + std::to_string(code);
  }
}

void check_params(const VolumeParams& p) {
  if (!std::isfinite(p.edge_length) || p.edge_length < 0)
    throw InvalidInput(
        "volume: edge_length must be a finite number ≥ 0 (0 = the median surface "
        "edge length), got " +
        fmt(p.edge_length));
  if (!std::isfinite(p.radius_edge) || p.radius_edge < 1.0)
    throw InvalidInput("volume: radius_edge must be ≥ 1 (TetGen may not terminate below), got " +
                       fmt(p.radius_edge));
  if (!std::isfinite(p.min_dihedral_deg) || p.min_dihedral_deg < 0 || p.min_dihedral_deg > 30)
    throw InvalidInput("volume: min_dihedral_deg must be in [0, 30] degrees, got " +
                       fmt(p.min_dihedral_deg));
}

void check_labels(const TriMesh& m) {
  if (!m.has_labels())
    throw InvalidInput(std::string(kWhat) +
                       ": the surface has no face labels (CellEntityIds); a capped, labelled "
                       "surface is expected (wall 1, outlets 2..)");
  for (int32_t t = 0; t < m.num_triangles(); ++t)
    if (m.face_labels[t] < 1) {
      const Tri& f = m.triangles[t];
      throw InvalidInput(std::string(kWhat) + ": triangle " + std::to_string(t) + " at " +
                         at((m.points[f[0]] + m.points[f[1]] + m.points[f[2]]) / 3.0) +
                         " has label " + std::to_string(m.face_labels[t]) +
                         "; labels must be ≥ 1 (wall 1, outlets 2..)");
    }
}

double signed_tet_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

}  // namespace

std::string tetgen_switches(const VolumeParams& p, double max_volume, bool sized) {
  std::string s = "pq" + fmt(p.radius_edge) + "/" + fmt(p.min_dihedral_deg);
  char buf[64];
  std::snprintf(buf, sizeof buf, "a%.6e", max_volume);
  s += buf;
  if (sized) s += "m";
  s += "O" + std::to_string(p.optimize_level) + "/7";  // TetGen reads one digit
  s += "o/" + fmt(p.optimize_max_dihedral_deg);
  if (p.preserve_surface) s += "YM";
  s += "nz";
  return s;
}

TetMesh tetrahedralize_surface(const TriMesh& capped, const VolumeParams& p,
                               const std::vector<double>& sizes,
                               std::vector<int32_t>* face_neighbours) {
  if (detail::tetgen_terminate_replaced() != 1) throw StageError("volume: TetGen not set up");
  check_params(p);
  require_closed_manifold(capped, kWhat);
  check_labels(capped);
  require_no_self_intersection(capped, kWhat);

  const bool sized = !sizes.empty();
  if (sized && static_cast<int32_t>(sizes.size()) != capped.num_vertices())
    throw InvalidInput("volume: " + std::to_string(sizes.size()) + " point sizes for " +
                       std::to_string(capped.num_vertices()) + " vertices");
  double h = p.edge_length > 0 ? p.edge_length : median_edge_length(capped);
  double h_min = h;
  if (sized) {
    h = 0, h_min = 1e300;
    for (double s : sizes) {
      if (!(s > 0) || !std::isfinite(s))
        throw InvalidInput("volume: a point size is not a number > 0");
      h = std::max(h, s), h_min = std::min(h_min, s);
    }
  }
  const double max_volume = h * h * h / (6.0 * std::sqrt(2.0));
  const std::string switches = tetgen_switches(p, max_volume, sized);
  StageLog log(
      "volume: tetrahedralize (TetGen -" + switches +
      (sized ? ", h = " + fmt(h_min) + " … " + fmt(h) + " mm)" : ", H = " + fmt(h) + " mm)"));

  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = capped.num_vertices();
  in.pointlist = new REAL[3 * static_cast<size_t>(in.numberofpoints)];
  for (int32_t v = 0; v < capped.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * static_cast<size_t>(v) + k] = capped.points[v][k];
  in.numberoffacets = capped.num_triangles();
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  in.facetmarkerlist = new int[in.numberoffacets];
  for (int32_t t = 0; t < capped.num_triangles(); ++t) {
    tetgenio::facet& f = in.facetlist[t];
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&f.polygonlist[0]);
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) f.polygonlist[0].vertexlist[k] = capped.triangles[t][k];
    in.facetmarkerlist[t] = capped.face_labels[t];
  }
  if (sized) {
    in.numberofpointmtrs = 1;
    in.pointmtrlist = new REAL[sizes.size()];
    for (size_t v = 0; v < sizes.size(); ++v) in.pointmtrlist[v] = sizes[v];
  }

  // Quality refinement with a high dihedral bound may never converge (TetGen then adds
  // points until memory runs out), so the number of added points is capped far above
  // what a converging run needs (measured: up to ~10 tets per H³/(6√2) of volume).
  const double enclosed = std::abs(signed_volume(capped));
  const double ideal =
      sized ? enclosed / (h_min * h_min * h_min / (6.0 * std::sqrt(2.0))) : enclosed / max_volume;
  const double steiner_cap =
      std::min(1.5e9, std::max(1e5, 20.0 * ideal + 4.0 * capped.num_vertices()));

  tetgenbehavior b;
  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  std::string printed;
  {
    // Phase lines as TetGen reaches them; its whole report only when not quiet. Its
    // warnings are told once it succeeds (when it fails, the error says what it said).
    std::vector<std::string> warnings;
    Stopwatch phase_clock;
    const bool pass_all = !p.quiet;
    StdoutPipe capture([&](const std::string& line) {
      if (line.empty()) return;
      if (pass_all) log_info("tetgen: " + line);
      for (const Phase& ph : kPhases) {
        const size_t at_key = line.find(ph.key);
        if (at_key == std::string::npos) continue;
        const std::string secs = line.substr(at_key + std::strlen(ph.key));
        log_info("volume: TetGen " + std::string(ph.name) + ": " + fmt(std::atof(secs.c_str())) +
                 " s (" + fmt(phase_clock.seconds()) + " s in TetGen)");
      }
      if (!pass_all && line.find("Warning") != std::string::npos) warnings.push_back(line);
    });
    try {
      if (!b.parse_commandline(sw.data()))
        throw StageError("volume: TetGen refused the switches -" + switches + ": " +
                         last_lines(capture.restore(), 2));
      b.maxvolume = max_volume;  // the exact value, not its printed form
      b.steinerleft = static_cast<int>(steiner_cap);
      tetrahedralize(&b, &in, &out);
    } catch (int code) {
      printed = capture.restore();
      const std::string said = last_lines(printed, 3);
      throw StageError("volume: TetGen failed (-" + switches + "): " + tetgen_cause(code) +
                       (said.empty() ? "" : "; TetGen said: " + said));
    } catch (const StageError&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw StageError("volume: TetGen failed (-" + switches + "): out of memory");
    } catch (const std::exception& e) {
      throw StageError("volume: TetGen failed (-" + switches + "): " + e.what());
    } catch (...) {
      throw StageError("volume: TetGen failed (-" + switches + "): unknown exception");
    }
    printed = capture.restore();
    const size_t shown = std::min<size_t>(warnings.size(), 10);
    for (size_t i = 0; i < shown; ++i) log_warning("tetgen: " + warnings[i]);
    if (warnings.size() > shown)
      log_warning("tetgen: " + std::to_string(warnings.size() - shown) +
                  " more warnings like these");
  }
  if (static_cast<double>(out.numberofpoints) - in.numberofpoints >= steiner_cap)
    throw StageError("volume: TetGen did not converge (-" + switches + "): it reached the cap of " +
                     std::to_string(static_cast<int64_t>(steiner_cap)) +
                     " added points without meeting radius_edge " + fmt(p.radius_edge) +
                     " and min_dihedral_deg " + fmt(p.min_dihedral_deg) +
                     "; lower min_dihedral_deg (values above ~18 often fail) or raise radius_edge");

  if (out.numberoftetrahedra <= 0 || out.tetrahedronlist == nullptr)
    throw StageError("volume: TetGen produced no tetrahedra (-" + switches + ")");
  if (out.numberoftrifaces <= 0 || out.trifacelist == nullptr || out.trifacemarkerlist == nullptr)
    throw StageError("volume: TetGen produced no labelled boundary faces (-" + switches + ")");
  if (out.numberofcorners != 4)
    throw StageError("volume: TetGen produced " + std::to_string(out.numberofcorners) +
                     "-node tetrahedra; 4 expected");
  const int base = out.firstnumber;

  TetMesh mesh;
  // Jettison points no tet uses (TetGen may keep duplicated input points), keeping the
  // order so input vertices keep their indices.
  std::vector<int32_t> remap(static_cast<size_t>(out.numberofpoints), -1);
  for (int64_t i = 0; i < 4 * static_cast<int64_t>(out.numberoftetrahedra); ++i) {
    const int v = out.tetrahedronlist[i] - base;
    if (v < 0 || v >= out.numberofpoints)
      throw StageError("volume: TetGen output tet " + std::to_string(i / 4) + " refers to point " +
                       std::to_string(v));
    remap[v] = 0;
  }
  int32_t n_used = 0;
  for (auto& r : remap)
    if (r == 0) r = n_used++;
  mesh.points.resize(n_used);
  for (int v = 0; v < out.numberofpoints; ++v)
    if (remap[v] >= 0)
      mesh.points[remap[v]] = Vec3(out.pointlist[3 * static_cast<size_t>(v)],
                                   out.pointlist[3 * static_cast<size_t>(v) + 1],
                                   out.pointlist[3 * static_cast<size_t>(v) + 2]);

  mesh.tets.resize(out.numberoftetrahedra);
  int64_t flat = 0;
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    auto& k = mesh.tets[t];
    for (int j = 0; j < 4; ++j)
      k[j] = remap[out.tetrahedronlist[4 * static_cast<size_t>(t) + j] - base];
    const double vol = signed_tet_volume(mesh.points[k[0]], mesh.points[k[1]], mesh.points[k[2]],
                                         mesh.points[k[3]]);
    if (vol < 0) std::swap(k[2], k[3]);
    if (vol == 0) ++flat;
  }
  if (flat > 0)
    throw StageError("volume: TetGen produced " + std::to_string(flat) +
                     " tetrahedra of zero volume (-" + switches + ")");

  // Boundary faces of the tets: the faces opposite corner i of tet t with no neighbour
  // there (TetGen's neighbour list, -n). TetGen 1.5.0's face-to-tet list (-nn) is not
  // reliable (it reports tet 0 for every face), so ownership is found by matching.
  struct TetFace {
    std::array<int32_t, 3> key;  // sorted corners
    int32_t tet, apex;
  };
  std::vector<TetFace> open;
  if (out.neighborlist == nullptr)
    throw StageError("volume: TetGen produced no neighbour list (-" + switches + ")");
  for (int t = 0; t < out.numberoftetrahedra; ++t)
    for (int i = 0; i < 4; ++i) {
      if (out.neighborlist[4 * static_cast<size_t>(t) + i] >= 0) continue;
      // TetGen's corner order (mesh.tets may have two corners swapped for orientation).
      std::array<int32_t, 4> k;
      for (int j = 0; j < 4; ++j)
        k[j] = remap[out.tetrahedronlist[4 * static_cast<size_t>(t) + j] - base];
      std::array<int32_t, 3> key{k[(i + 1) % 4], k[(i + 2) % 4], k[(i + 3) % 4]};
      std::sort(key.begin(), key.end());
      open.push_back({key, t, k[i]});
    }
  std::sort(open.begin(), open.end(),
            [](const TetFace& a, const TetFace& b) { return a.key < b.key; });
  std::vector<char> matched(open.size(), 0);

  const int nf = out.numberoftrifaces;
  mesh.boundary_faces.resize(nf);
  mesh.boundary_labels.resize(nf);
  mesh.boundary_face_tet.resize(nf);
  for (int f = 0; f < nf; ++f) {
    Tri tri;
    for (int j = 0; j < 3; ++j) {
      const int v = out.trifacelist[3 * static_cast<size_t>(f) + j] - base;
      if (v < 0 || v >= out.numberofpoints || remap[v] < 0)
        throw StageError("volume: TetGen boundary face " + std::to_string(f) +
                         " refers to a point no tet uses");
      tri[j] = remap[v];
    }
    const Vec3 c = (mesh.points[tri[0]] + mesh.points[tri[1]] + mesh.points[tri[2]]) / 3.0;
    std::array<int32_t, 3> key{tri[0], tri[1], tri[2]};
    std::sort(key.begin(), key.end());
    const auto it = std::lower_bound(
        open.begin(), open.end(), key,
        [](const TetFace& a, const std::array<int32_t, 3>& k) { return a.key < k; });
    if (it == open.end() || it->key != key)
      throw InvalidInput(std::string(kWhat) + ": the surface face near " + at(c) + " (label " +
                         std::to_string(out.trifacemarkerlist[f]) +
                         ") has the meshed volume on both sides: one surface component lies "
                         "inside another, which is not supported");
    const size_t slot = static_cast<size_t>(it - open.begin());
    if (matched[slot])
      throw StageError("volume: TetGen listed the boundary face near " + at(c) + " twice");
    matched[slot] = 1;
    // Outward: the owning tet's fourth vertex lies behind the face.
    if (signed_tet_volume(mesh.points[tri[0]], mesh.points[tri[1]], mesh.points[tri[2]],
                          mesh.points[it->apex]) > 0)
      std::swap(tri[1], tri[2]);
    const int marker = out.trifacemarkerlist[f];
    if (marker < 1)
      throw StageError("volume: TetGen boundary face near " + at(c) + " carries no label");
    mesh.boundary_faces[f] = tri;
    mesh.boundary_labels[f] = marker;
    mesh.boundary_face_tet[f] = it->tet;
  }
  if (static_cast<size_t>(nf) != open.size())
    throw StageError("volume: TetGen reported " + std::to_string(nf) +
                     " boundary faces but the "
                     "tets have " +
                     std::to_string(open.size()) + " faces without a neighbour");

  if (face_neighbours) {
    // TetGen's neighbour i is across the face opposite corner i (-1: none); the corners
    // swapped for orientation above swap their faces too.
    std::vector<int32_t>& nb = *face_neighbours;
    nb.assign(out.neighborlist, out.neighborlist + 4 * static_cast<size_t>(out.numberoftetrahedra));
    for (int t = 0; t < out.numberoftetrahedra; ++t) {
      const size_t o = 4 * static_cast<size_t>(t);
      if (mesh.tets[t][2] != remap[out.tetrahedronlist[o + 2] - base])
        std::swap(nb[o + 2], nb[o + 3]);
      for (size_t j = o; j < o + 4; ++j)
        if (nb[j] >= 0) nb[j] -= base;
    }
  }
  const double s = log.seconds();
  log.finish(std::to_string(mesh.tets.size()) + " tets, " + std::to_string(mesh.points.size()) +
             " points, " + std::to_string(nf) + " boundary faces, " +
             fmt(s > 0 ? static_cast<double>(mesh.tets.size()) / s : 0.0) + " tets/s");
  return mesh;
}

}  // namespace arbor
