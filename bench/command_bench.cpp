// Times the commands as a user runs them, file in and file out, beside the in-memory
// figures of outlets_bench and image_bench:
//  - outlets: `arbormesh outlets IN --tips-only --report R` and `arbormesh outlets IN -o OUT
//    --report R`, each a child process (wall time from fork to exit, peak RSS of the command
//    and of its reader process from wait4), with the per-stage split of the report's
//    timings_s; beside them the time VTK alone needs to read the same file
//    (vtkXMLPolyDataReader::Update in this process) and arbormesh's own read_surface;
//  - surface: `arbormesh surface MASK -o OUT`, and the same steps in this process one by one
//    (read the mask, marching cubes, the smoothing sweeps, undo_crossings, the checks, write);
//  - io: in this process, reading each tree (VTK alone, arbormesh read_surface) and writing it
//    as .vtp (arbormesh write_surface; VTK's writer with its defaults, which is what
//    write_surface did before: appended base64 + zlib; and appended raw binary with zlib
//    level 1, LZ4 or no compression), each with its file size and VTK's time to read it back;
//  - volume: `arbormesh volume CAPPED -o DIR`, and in this process read, mesh_volume (sizing,
//    remesh, TetGen, slivers), mesh_quality and each writer, with the share of the quality
//    pass and the writers in the whole stage.
// Medians of --runs runs per cell.
//   command_bench [--cache DIR] [--runs N] [--sizes 100k,1M,3M] [--threads N]
//                 [--stages outlets,io,surface,volume] [--grids 256,512] [--volume-size 100k]
//                 [--volume-runs N] [--arbormesh EXE] [--input FILE] [--results FILE.json]
// --input FILE times the outlet commands on that surface file instead of the --sizes trees.
// Surfaces are the cached phantom trees of outlets_bench (--cache, default
// /tmp/arbormesh-bench); the commands' outputs go to DIR/commands/.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdlib>
#include <map>

#include "bench/bench_common.h"
#include "bench/bench_options.h"
#include "core/mesh_check.h"
#include "segmentation/image_io.h"
#include "surface/undo_crossings.h"
#include "surface/vtk_convert.h"
#include "volume/mesh_volume.h"
#include "volume/quality.h"
#include "volume/write_gmsh.h"
#include "volume/write_openfoam.h"
#include "volume/write_simvascular.h"
#include "volume/write_vtu.h"

using namespace arbor;
using namespace arbor::bench;

namespace {

struct CommandRun {
  double wall = 0;      ///< seconds from fork to exit
  double peak_mib = 0;  ///< largest RSS of the command or of a process it waited for
  int status = -1;
};

/// Runs `args` (args[0] = program) with stdout and stderr sent to `log`, and waits.
CommandRun run_command(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  Stopwatch clock;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("command_bench: fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  CommandRun r;
  r.wall = clock.seconds();
  r.peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kB on Linux
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (r.status != 0) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    throw std::runtime_error("command_bench: `" + args[0] + " " + args[1] + "` failed (status " +
                             std::to_string(r.status) + "): " + ss.str());
  }
  return r;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

double vtk_read_seconds(const std::string& path) {
  Stopwatch clock;
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  const double s = clock.seconds();
  if (r->GetOutput() == nullptr || r->GetOutput()->GetNumberOfCells() == 0)
    throw std::runtime_error("command_bench: VTK read nothing from " + path);
  return s;
}

bool has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Medians of named figures over runs.
struct Medians {
  std::map<std::string, std::vector<double>> v;
  void add(const std::string& k, double x) { v[k].push_back(x); }
  double operator()(const std::string& k) const {
    const auto it = v.find(k);
    return it == v.end() ? NAN : median(it->second);
  }
};

// The report's timings_s of the outlet stage, keys as written (missing: NaN).
void add_timings(Medians& m, const std::string& prefix, const nlohmann::json& t) {
  for (const char* k :
       {"read", "check_input", "refine", "find", "plan", "prepare", "curvature", "seeds",
        "flat_ends", "growth", "truncation", "capping", "checks", "write", "total"})
    m.add(prefix + k, t.contains(k) ? t[k].get<double>() : NAN);
}

struct Options {
  std::string cache = "/tmp/arbormesh-bench", exe = ARBORMESH_EXE, input, results;
  int runs = 5, volume_runs = 3, threads = 2;
  std::vector<std::string> sizes = {"100k", "1M", "3M"},
                           stages = {"outlets", "io", "surface", "volume"};
  std::vector<int> grids = {256, 512};
  std::string volume_size = "100k";
};

nlohmann::json bench_outlets(const Options& o, const std::string& work) {
  std::printf(
      "\noutlets commands: median of %d runs, %d threads; vtk_s = vtkXMLPolyDataReader alone on "
      "the same "
      "file (in process); read_s = arbormesh read_surface (in process); tips/outl = the commands' "
      "wall "
      "time; chk = manifold check and orientation, refn = coarse-tube refinement with its crossing "
      "test and topology; other = timings_s.total minus the listed parts (planning, report)\n",
      o.runs, o.threads);
  std::printf(
      "%-8s %9s %6s %6s %6s | %6s %6s %6s %6s %6s | %6s %6s %6s %6s %6s %6s %6s %6s %6s %6s %6s "
      "%6s %6s | %7s %6s %7s\n",
      "size", "tris", "MiB", "vtk_s", "read_s", "tips", "t.tot", "t.read", "t/vtk", "t.B/tri",
      "outl", "read", "chk", "refn", "prep", "curv", "grow", "trunc", "cap", "check", "write",
      "other", "total", "o/vtk", "peakMiB", "B/tri");
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::pair<std::string, std::string>> inputs;  // name, path
  if (!o.input.empty())
    inputs.push_back({std::filesystem::path(o.input).filename().string(), o.input});
  else
    for (const SurfaceSpec& s : select_specs([&] {
           std::string l;
           for (const std::string& x : o.sizes) l += (l.empty() ? "" : ",") + x;
           return l;
         }()))
      inputs.push_back({s.name, load_or_make(s, o.cache).path});
  const std::string th = std::to_string(o.threads);
  for (const auto& [name, path] : inputs) {
    const TriMesh mesh = read_surface(path);
    const double T = mesh.num_triangles();
    const double mib = static_cast<double>(std::filesystem::file_size(path)) / 1048576.0;
    Medians m;
    for (int r = 0; r < o.runs; ++r) {
      m.add("vtk", vtk_read_seconds(path));
      Stopwatch c;
      const TriMesh again = read_surface(path);
      m.add("read", c.seconds());
      const std::string rep_t = work + "/" + name + "_tips.json",
                        rep_o = work + "/" + name + "_outlets.json";
      const CommandRun tips = run_command(
          {o.exe, "-q", "outlets", path, "--tips-only", "--report", rep_t, "--threads", th},
          work + "/" + name + "_tips.log");
      m.add("tips_wall", tips.wall);
      m.add("tips_peak", tips.peak_mib);
      add_timings(m, "t.", read_json(rep_t)["timings_s"]);
      const CommandRun outl =
          run_command({o.exe, "-q", "outlets", path, "-o", work + "/" + name + "_capped.vtp",
                       "--report", rep_o, "--threads", th},
                      work + "/" + name + "_outlets.log");
      m.add("outl_wall", outl.wall);
      m.add("outl_peak", outl.peak_mib);
      add_timings(m, "o.", read_json(rep_o)["timings_s"]);
    }
    double listed = 0;
    for (const char* k :
         {"o.read", "o.check_input", "o.refine", "o.prepare", "o.curvature", "o.seeds",
          "o.flat_ends", "o.growth", "o.truncation", "o.capping", "o.checks", "o.write"})
      if (!std::isnan(m(k))) listed += m(k);
    const double other = m("o.total") - listed;
    std::printf(
        "%-8s %9.0f %6.1f %6.3f %6.3f | %6.3f %6.3f %6.3f %6.1f %7.0f | %6.3f %6.3f %6.3f %6.3f "
        "%6.3f %6.3f %6.3f %6.3f "
        "%6.3f %6.3f %6.3f %6.3f %6.3f %6.1f | %7.1f %6.0f\n",
        name.c_str(), T, mib, m("vtk"), m("read"), m("tips_wall"), m("t.total"), m("t.read"),
        m("tips_wall") / m("vtk"), m("tips_peak") * 1048576.0 / T, m("outl_wall"), m("o.read"),
        m("o.check_input"), m("o.refine"), m("o.prepare"), m("o.curvature"),
        m("o.growth") + m("o.seeds") + m("o.flat_ends"), m("o.truncation"), m("o.capping"),
        m("o.checks"), m("o.write"), other, m("o.total"), m("outl_wall") / m("vtk"), m("outl_peak"),
        m("outl_peak") * 1048576.0 / T);
    std::fflush(stdout);
    nlohmann::json row = {{"size", name}, {"file", path}, {"triangles", T}, {"file_mib", mib}};
    for (const auto& [k, v] : m.v) row[k] = median(v);
    rows.push_back(row);
  }
  return rows;
}

// VTK's XML writer on `poly`: mode "default" (VTK's defaults: appended, base64, zlib),
// "zlib1", "lz4", "none" (appended raw binary with that compressor). Returns seconds.
double vtk_write_seconds(vtkPolyData* poly, const std::string& mode, const std::string& path) {
  Stopwatch clock;
  auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  w->SetInputData(poly);
  w->SetFileName(path.c_str());
  w->SetDataModeToAppended();
  if (mode != "default") {
    w->EncodeAppendedDataOff();
    if (mode == "zlib1") {
      w->SetCompressorTypeToZLib();
      w->SetCompressionLevel(1);
    } else if (mode == "lz4") {
      w->SetCompressorTypeToLZ4();
    } else {
      w->SetCompressorTypeToNone();
    }
  }
  if (w->Write() != 1) throw std::runtime_error("command_bench: VTK could not write " + path);
  return clock.seconds();
}

nlohmann::json bench_io(const Options& o, const std::string& work) {
  std::printf(
      "\nsurface files in this process: median of %d runs; vtk_s = vtkXMLPolyDataReader alone on "
      "the input; "
      "read_s = arbormesh read_surface; write = arbormesh write_surface to .vtp; then VTK's writer "
      "on the "
      "same surface (to_vtk included) with its defaults (appended base64 + zlib: what "
      "write_surface did "
      "before), and appended raw binary with zlib level 1, LZ4, no compression; MiB = file size, "
      "rd = VTK "
      "alone reading that file back\n",
      o.runs);
  std::printf(
      "%-6s %9s %6s %6s | %6s %6s %6s | %6s %6s %6s | %6s %6s %6s | %6s %6s %6s | %6s %6s %6s\n",
      "size", "tris", "vtk_s", "read_s", "write", "MiB", "rd", "dflt", "MiB", "rd", "zlib1", "MiB",
      "rd", "lz4", "MiB", "rd", "none", "MiB", "rd");
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::pair<std::string, std::string>> inputs;
  if (!o.input.empty())
    inputs.push_back({std::filesystem::path(o.input).filename().string(), o.input});
  else
    for (const std::string& size : o.sizes)
      inputs.push_back({size, load_or_make(select_specs(size).at(0), o.cache).path});
  for (const auto& [name, path] : inputs) {
    Medians m;
    int64_t tris = 0;
    std::map<std::string, double> mib;
    for (int r = 0; r < o.runs; ++r) {
      m.add("vtk", vtk_read_seconds(path));
      Stopwatch c;
      const TriMesh mesh = read_surface(path);
      m.add("read", c.seconds());
      tris = mesh.num_triangles();
      const std::string out = work + "/" + name + "_io_arbormesh.vtp";
      c.restart();
      write_surface(mesh, out);
      m.add("write", c.seconds());
      mib["write"] = static_cast<double>(std::filesystem::file_size(out)) / 1048576.0;
      m.add("write_rd", vtk_read_seconds(out));
      for (const char* mode : {"default", "zlib1", "lz4", "none"}) {
        const std::string f = work + "/" + name + "_io_" + mode + ".vtp";
        c.restart();
        const vtkSmartPointer<vtkPolyData> poly = to_vtk(mesh);
        vtk_write_seconds(poly, mode, f);
        m.add(mode, c.seconds());
        mib[mode] = static_cast<double>(std::filesystem::file_size(f)) / 1048576.0;
        m.add(std::string(mode) + "_rd", vtk_read_seconds(f));
      }
    }
    std::printf(
        "%-6s %9lld %6.3f %6.3f | %6.3f %6.1f %6.3f | %6.3f %6.1f %6.3f | %6.3f %6.1f %6.3f | "
        "%6.3f %6.1f %6.3f "
        "| %6.3f %6.1f %6.3f\n",
        name.c_str(), static_cast<long long>(tris), m("vtk"), m("read"), m("write"), mib["write"],
        m("write_rd"), m("default"), mib["default"], m("default_rd"), m("zlib1"), mib["zlib1"],
        m("zlib1_rd"), m("lz4"), mib["lz4"], m("lz4_rd"), m("none"), mib["none"], m("none_rd"));
    std::fflush(stdout);
    nlohmann::json row = {{"size", name}, {"file", path}, {"triangles", tris}};
    for (const auto& [k, v] : m.v) row[k] = median(v);
    for (const auto& [k, v] : mib) row[k + "_mib"] = v;
    rows.push_back(row);
  }
  return rows;
}

// The 33-tip tree image_bench uses, as a mask filling an n³ grid (cached as .nii.gz).
std::string image_mask(int n, const std::string& cache) {
  const std::string path = cache + "/mask_g5_s11_" + std::to_string(n) + ".nii.gz";
  if (std::filesystem::exists(path)) return path;
  PhantomParams p;
  p.generations = 5;
  p.seed = 11;
  const PhantomTree tree = make_phantom_tree(p);
  const double spacing = tree.bounds().size().maxCoeff() / (n - 8);
  const ImageGeometry geo = phantom_geometry(tree, spacing);
  write_mask(rasterize_mask(tree, geo), path);
  return path;
}

nlohmann::json bench_surface(const Options& o, const std::string& work) {
  std::printf(
      "\nsurface command: median of %d runs; surf = `arbormesh surface MASK -o S.vtp` wall; then "
      "the same "
      "steps in this process: read mask, marching cubes, 20 smoothing sweeps, undo_crossings, "
      "checks, write\n",
      o.runs);
  std::printf("%-6s %10s %9s | %7s %7s | %6s %6s %7s %7s %6s %6s %7s\n", "grid", "voxels", "tris",
              "surf", "peakMiB", "read", "mcubes", "sweeps", "undo_x", "checks", "write", "sum");
  nlohmann::json rows = nlohmann::json::array();
  for (const int n : o.grids) {
    const std::string mask_path = image_mask(n, o.cache);
    const std::string out = work + "/surface_" + std::to_string(n) + ".vtp";
    Medians m;
    int64_t tris = 0, voxels = 0;
    for (int r = 0; r < o.runs; ++r) {
      const CommandRun c =
          run_command({o.exe, "-q", "surface", mask_path, "-o", out}, out + ".log");
      m.add("wall", c.wall);
      m.add("peak", c.peak_mib);
      Stopwatch s;
      const MaskImage mask = read_mask(mask_path);
      m.add("read", s.seconds());
      voxels = mask.geometry.num_voxels();
      s.restart();
      TriMesh mesh = extract_surface(mask);
      m.add("mcubes", s.seconds());
      s.restart();
      check_mesh(mesh, "marching cubes");
      double checks = s.seconds();
      s.restart();
      const Topology topo = build_topology(mesh);
      const std::vector<Vec3> before = mesh.points;
      volume_conserving_smooth(mesh, topo, SmoothParams{}.iterations, SmoothParams{}.relaxation);
      m.add("sweeps", s.seconds());
      s.restart();
      undo_crossings(mesh, topo, before, "smoothed surface");
      m.add("undo", s.seconds());
      s.restart();
      check_mesh(mesh, "smoothed");
      m.add("checks", checks + s.seconds());
      s.restart();
      write_surface(mesh, out);
      m.add("write", s.seconds());
      tris = mesh.num_triangles();
    }
    const double sum = m("read") + m("mcubes") + m("sweeps") + m("undo") + m("checks") + m("write");
    std::printf("%-6d %10lld %9lld | %7.3f %7.1f | %6.3f %6.3f %7.3f %7.3f %6.3f %6.3f %7.3f\n", n,
                static_cast<long long>(voxels), static_cast<long long>(tris), m("wall"), m("peak"),
                m("read"), m("mcubes"), m("sweeps"), m("undo"), m("checks"), m("write"), sum);
    std::fflush(stdout);
    nlohmann::json row = {{"grid", n}, {"voxels", voxels}, {"triangles", tris}};
    for (const auto& [k, v] : m.v) row[k] = median(v);
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json bench_volume(const Options& o, const std::string& work) {
  const std::vector<SurfaceSpec> specs = select_specs(o.volume_size);
  const BenchSurface bs = load_or_make(specs.at(0), o.cache);
  const std::string capped = work + "/" + o.volume_size + "_volume_input.vtp";
  if (!std::filesystem::exists(capped))
    run_command({o.exe, "-q", "outlets", bs.path, "-o", capped}, capped + ".log");
  std::printf(
      "\nvolume command on the capped %s tree: median of %d runs; vol = `arbormesh volume CAPPED "
      "-o DIR` "
      "(vtu, msh, simvascular) wall; then in this process: read, sizing, remesh, TetGen, slivers, "
      "quality, "
      "writers; q+w = quality + the three default writers, share = q+w / in-process sum\n",
      o.volume_size.c_str(), o.volume_runs);
  std::printf("%-6s %8s | %7s %7s | %6s %6s %6s %7s %6s %6s %6s %6s %6s %6s %7s %6s %6s\n", "size",
              "tets", "vol", "peakMiB", "read", "sizing", "remesh", "tetgen", "sliver", "qual",
              "vtu", "msh", "simv", "foam", "sum", "q+w", "share");
  Medians m;
  int64_t tets = 0;
  for (int r = 0; r < o.volume_runs; ++r) {
    const std::string dir = work + "/volume_" + o.volume_size;
    const CommandRun c = run_command({o.exe, "-q", "volume", capped, "-o", dir}, dir + ".log");
    m.add("wall", c.wall);
    m.add("peak", c.peak_mib);
    Stopwatch s;
    const TriMesh surface = read_surface(capped);
    m.add("read", s.seconds());
    VolumeResult vr = mesh_volume(surface, VolumeParams{});
    m.add("sizing", vr.seconds_sizing);
    m.add("remesh", vr.seconds_remesh);
    m.add("tetgen", vr.seconds_tetgen);
    m.add("slivers", vr.seconds_slivers);
    tets = vr.mesh.num_tets();
    s.restart();
    mesh_quality(vr.mesh, vr.surface);
    m.add("quality", s.seconds());
    s.restart();
    write_vtu(vr.mesh, dir + "_inproc/mesh.vtu");
    m.add("vtu", s.seconds());
    s.restart();
    write_gmsh(vr.mesh, dir + "_inproc/mesh.msh", 2);
    m.add("msh", s.seconds());
    s.restart();
    write_simvascular(vr.mesh, dir + "_inproc/mesh-complete", 2);
    m.add("simvascular", s.seconds());
    s.restart();
    write_openfoam(vr.mesh, dir + "_inproc/openfoam", 2);
    m.add("openfoam", s.seconds());
  }
  const double qw = m("quality") + m("vtu") + m("msh") + m("simvascular");
  const double sum = m("read") + m("sizing") + m("remesh") + m("tetgen") + m("slivers") + qw;
  std::printf(
      "%-6s %8lld | %7.3f %7.1f | %6.3f %6.3f %6.3f %7.3f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f "
      "%7.3f %6.3f "
      "%5.1f%%\n",
      o.volume_size.c_str(), static_cast<long long>(tets), m("wall"), m("peak"), m("read"),
      m("sizing"), m("remesh"), m("tetgen"), m("slivers"), m("quality"), m("vtu"), m("msh"),
      m("simvascular"), m("openfoam"), sum, qw, 100.0 * qw / sum);
  std::fflush(stdout);
  nlohmann::json row = {{"size", o.volume_size}, {"tets", tets}};
  for (const auto& [k, v] : m.v) row[k] = median(v);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  parse_bench_options(argc, argv, "command_bench",
                      "command_bench [--cache DIR] [--runs N] [--sizes 100k,1M,3M] [--threads N] "
                      "[--stages outlets,io,surface,volume] [--grids 256,512] [--volume-size 100k] "
                      "[--volume-runs N] [--arbormesh EXE] [--input FILE] [--results FILE.json]",
                      [&](const std::string& a, const std::string& v) {
                        if (a == "--cache")
                          o.cache = v;
                        else if (a == "--runs")
                          o.runs = std::max(1, std::atoi(v.c_str()));
                        else if (a == "--volume-runs")
                          o.volume_runs = std::max(1, std::atoi(v.c_str()));
                        else if (a == "--sizes")
                          o.sizes = split_list(v);
                        else if (a == "--threads")
                          o.threads = std::max(1, std::atoi(v.c_str()));
                        else if (a == "--stages")
                          o.stages = split_list(v);
                        else if (a == "--grids")
                          o.grids = split_ints(v);
                        else if (a == "--volume-size")
                          o.volume_size = v;
                        else if (a == "--arbormesh")
                          o.exe = v;
                        else if (a == "--input")
                          o.input = v;
                        else if (a == "--results")
                          o.results = v;
                        else
                          return false;
                        return true;
                      });
  set_verbosity(Verbosity::quiet);
  const std::string work = o.cache + "/commands";
  std::filesystem::create_directories(work);
  std::printf("command_bench: %s\n", o.exe.c_str());
  nlohmann::json out = {
      {"format", "arbormesh.command_bench/1"}, {"runs", o.runs}, {"threads", o.threads}};
  try {
    if (has(o.stages, "outlets")) out["outlets"] = bench_outlets(o, work);
    if (has(o.stages, "io")) out["io"] = bench_io(o, work);
    if (has(o.stages, "surface")) out["surface"] = bench_surface(o, work);
    if (has(o.stages, "volume")) out["volume"] = bench_volume(o, work);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
  if (!o.results.empty()) {
    AtomicOutput f(o.results);
    std::ofstream s(f.temp_path());
    s << out.dump(1) << "\n";
    s.close();
    f.commit();
  }
  return 0;
}
