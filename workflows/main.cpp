// arbormesh command line: parses arguments into the stage config structs and calls the
// stage functions (workflows/stages.h). Exit status: 0 ok, 2 bad usage/input, 3 stage failure.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/errors.h"
#include "core/log.h"
#include "workflows/config.h"
#include "workflows/runner.h"
#include "workflows/stages.h"
#include "workflows/version.h"

using namespace arbor;

namespace {

// Comma-separated numbers; InvalidInput "<option>: '<text>' is not <what>" otherwise.
std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& what) {
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InvalidInput(option + ": '" + text + "' is not " + what);
    }
  }
  return v;
}

Eigen::Vector3d parse_point(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option, "a point X,Y,Z");
  if (v.size() != 3) throw InvalidInput(option + ": '" + text + "' is not a point X,Y,Z");
  return {v[0], v[1], v[2]};
}

// One line per problem (a workflow can have several).
void print_error(const std::string& msg) {
  std::stringstream ss(msg);
  for (std::string line; std::getline(ss, line);) std::fprintf(stderr, "arbormesh: error: %s\n", line.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"arbormesh " + version() +
               ": image of a vessel or airway tree -> labelled CFD mesh, headless"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "arbormesh " + version());
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "no progress lines on stderr");
  app.add_flag("-v,--verbose", verbose, "more detail on stderr");

  // run
  std::string workflow, run_output_dir;
  std::vector<std::string> sets;
  bool force = false;
  auto* c_run = app.add_subcommand("run", "run a YAML workflow: image in, labelled CFD mesh out");
  c_run->add_option("WORKFLOW", workflow, "workflow file (.yaml)")->required();
  c_run->add_option("--output-dir", run_output_dir, "override output_dir");
  c_run->add_option("--set", sets, "override a key: --set surface.smoothing.iterations=30 (repeatable)");
  c_run->add_flag("--force", force, "re-run every stage, even those whose inputs and settings are unchanged");
  c_run->footer(workflow_keys_help());

  // segment
  SegmentConfig seg;
  std::vector<std::string> seg_seeds;
  bool no_largest = false, no_fill = false;
  double lower = 0, upper = 0;
  auto* c_seg = app.add_subcommand("segment", "threshold an image into a binary mask");
  c_seg->add_option("IMAGE", seg.input, "image file (.nii, .nii.gz, .nrrd, .mha, .mhd) or DICOM folder")->required();
  c_seg->add_option("-o,--output", seg.output, "mask file to write (.nii.gz)")->required();
  auto* o_lower = c_seg->add_option("--lower", lower, "lower threshold (inclusive); Otsu when no bound is given");
  auto* o_upper = c_seg->add_option("--upper", upper, "upper threshold (inclusive)");
  c_seg->add_option("--seed", seg_seeds, "keep the region connected to this physical point X,Y,Z (repeatable)");
  c_seg->add_option("--series-uid", seg.series_uid, "DICOM series to read (default: the one with most slices)");
  c_seg->add_flag("--no-largest-component", no_largest, "keep every component (default: largest only)");
  c_seg->add_flag("--no-fill-holes", no_fill, "do not fill interior cavities (default: fill)");

  // surface
  SurfaceConfig surf;
  std::string smoothing = "volume_conserving";
  auto* c_surf = app.add_subcommand("surface", "mask -> closed smoothed triangle surface");
  c_surf->add_option("MASK", surf.input, "mask image")->required();
  c_surf->add_option("-o,--output", surf.output, "surface to write (.vtp, .stl, .vtk, .obj, .ply)")->required();
  c_surf->add_option("--smoothing", smoothing, "volume_conserving | windowed_sinc | none")->capture_default_str();
  c_surf->add_option("--smoothing-iterations", surf.smooth.iterations, "smoothing sweeps")->capture_default_str();
  c_surf->add_option("--relaxation", surf.smooth.relaxation, "smoothing step factor in (0, 1]")->capture_default_str();

  // phantom
  PhantomConfig ph;
  auto* c_ph = app.add_subcommand("phantom", "synthetic tree image with known tips (for tests and demos)");
  c_ph->add_option("-o,--output", ph.output, "image to write (.nii.gz, .mha, .nrrd)");
  c_ph->add_option("--truth", ph.truth, "write the tips truth as JSON");
  c_ph->add_option("--surface", ph.surface, "write an analytic-quality surface (.vtp, .stl)");
  c_ph->add_option("--dicom", ph.dicom_dir, "also write the grayscale image as a DICOM series folder");
  c_ph->add_flag("--binary", ph.binary, "write the binary mask instead of a CT-like image");
  c_ph->add_option("--seed", ph.params.seed, "random seed")->capture_default_str();
  c_ph->add_option("--generations", ph.params.generations, "bifurcation levels")->capture_default_str();
  c_ph->add_option("--root-radius", ph.params.root_radius, "root radius in mm")->capture_default_str();
  c_ph->add_option("--min-radius", ph.params.min_radius, "stop branching below this radius (mm)")->capture_default_str();
  c_ph->add_option("--asymmetry", ph.params.asymmetry, "unequal split of the children (0 = equal)")->capture_default_str();
  c_ph->add_option("--branch-angle", ph.params.branch_angle_deg, "half-angle between children (deg)")->capture_default_str();
  c_ph->add_option("--curvature", ph.params.curvature, "bending of segments (0 = straight)")->capture_default_str();
  std::string ph_spacing = "0.25", ph_root_end = "round";
  c_ph->add_option("--spacing", ph_spacing, "voxel size in mm: X, or X,Y,Z for anisotropic voxels")->capture_default_str();
  c_ph->add_option("--length-factor", ph.params.length_factor, "segment length / its radius")->capture_default_str();
  c_ph->add_option("--noise", ph.params.noise_sigma, "Gaussian noise sigma of the grayscale image")->capture_default_str();
  c_ph->add_flag("--cut-root", ph.params.cut_root_at_border, "the root runs into the image border (flat end)");
  c_ph->add_option("--stub-share", ph.params.stub_share, "share of the leaves made short stubs (0..1)")->capture_default_str();
  c_ph->add_option("--stub-min-radii", ph.params.stub_min_radii, "a stub's apex lies at least this many radii beyond its base")
      ->capture_default_str();
  c_ph->add_option("--stub-max-radii", ph.params.stub_max_radii, "... and at most this many")->capture_default_str();
  c_ph->add_option("--stub-taper-share", ph.params.stub_taper_share, "share of the stubs that taper (0..1)")->capture_default_str();
  c_ph->add_option("--stub-taper", ph.params.stub_taper, "a tapered stub ends at U[this, 1) x its start radius")->capture_default_str();
  c_ph->add_option("--flat-end-share", ph.params.flat_end_share, "share of the leaves cut flat: plain, flared or bulbous (0..1)")
      ->capture_default_str();
  c_ph->add_option("--flare-ratio", ph.params.flare_ratio, "a flared end widens to this x r over its last 2 r")->capture_default_str();
  c_ph->add_option("--bulb-ratio", ph.params.bulb_ratio, "a bulbous end swells to this x r, ends at ~1.25 r")->capture_default_str();
  c_ph->add_option("--root-end", ph_root_end, "root end: round | flat | flared | bulbous")->capture_default_str();
  c_ph->add_option("--label-noise", ph.params.label_noise, "--binary: probability that a boundary voxel flips (0..0.5)")
      ->capture_default_str();

  // outlets
  OutletsConfig out;
  std::string inlet;
  auto* c_out = app.add_subcommand("outlets", "find the tips, cut them orthogonally, cap and label them");
  c_out->add_option("SURFACE", out.input, "closed surface (.vtp, .stl, .vtk, .obj, .ply)")->required();
  c_out->add_option("-o,--output", out.output, "capped surface to write (.vtp with CellEntityIds; .stl without)");
  c_out->add_option("--report", out.report, "outlet report JSON (default with --tips-only: stdout)");
  c_out->add_flag("--tips-only", out.tips_only, "identify and report the tips without cutting");
  c_out->add_option("--inlet", inlet, "the outlet nearest this point X,Y,Z is the inlet (default: the largest)");
  c_out->add_option("--split-caps", out.split_caps_dir, "also write one .vtp per cap into this folder");
  c_out->add_option("--growth-factor", out.params.growth_factor, "sphere enlargement per growth step")->capture_default_str();
  c_out->add_option("--orthogonality", out.params.orthogonality_deg, "minimum plane/surface angle (deg)")->capture_default_str();
  c_out->add_option("--min-radius", out.params.min_tip_radius, "smallest tip radius in mm")->capture_default_str();
  c_out->add_option("--threads", out.params.threads, "threads (0 = all)")->capture_default_str();

  // volume
  VolumeConfig vol;
  std::string formats = "vtu,msh,simvascular";
  auto* c_vol = app.add_subcommand("volume", "tetrahedral mesh of a capped surface, boundary faces tagged");
  c_vol->add_option("CAPPED", vol.input, "capped surface with CellEntityIds (from `arbormesh outlets`)")->required();
  c_vol->add_option("-o,--output", vol.output_dir, "output folder")->required();
  c_vol->add_option("--edge-length", vol.params.edge_length, "uniform target edge length in mm (0 = sized from the local radius)")->capture_default_str();
  c_vol->add_option("--cells-per-radius", vol.params.sizing.cells_per_radius, "edges per local vessel radius (h = r / k)")->capture_default_str();
  c_vol->add_option("--min-edge", vol.params.sizing.min_edge, "smallest radius-sized edge in mm (0 = no bound)")->capture_default_str();
  c_vol->add_option("--max-edge", vol.params.sizing.max_edge, "largest radius-sized edge in mm (0 = no bound)")->capture_default_str();
  c_vol->add_flag("!--no-remesh", vol.params.remesh, "keep the wall triangles as they are (default: remesh to size)");
  c_vol->add_option("--max-tets", vol.params.max_tets, "warn when more tets than this are expected")->capture_default_str();
  c_vol->add_option("--radius-edge", vol.params.radius_edge, "TetGen radius-edge bound")->capture_default_str();
  c_vol->add_option("--min-dihedral", vol.params.min_dihedral_deg, "TetGen dihedral target (deg)")->capture_default_str();
  c_vol->add_flag("!--no-preserve-surface", vol.params.preserve_surface, "let TetGen split surface triangles (default: keep them, -Y)");
  c_vol->add_option("--formats", formats, "comma-separated: vtu, msh, simvascular, openfoam")->capture_default_str();
  c_vol->add_option("--inlet-id", vol.inlet_id, "surface id named inlet in msh / SimVascular outputs")->capture_default_str();

  // demo
  std::string demo_dir = "out/demo";
  auto* c_demo = app.add_subcommand("demo", "built-in phantom through every stage; outputs in DIR");
  c_demo->add_option("DIR", demo_dir, "output folder")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A first word that names no command: say so (CLI11 only says a command is required).
    // (The options before the command are flags, so the first other word is the command.)
    int first = 1;
    while (first < argc && argv[first][0] == '-') ++first;
    if (first < argc && app.get_subcommands([&](CLI::App* c) { return c->get_name() == argv[first]; }).empty()) {
      print_error(std::string("unknown command '") + argv[first] + "' (see arbormesh --help)");
      return 2;
    }
    print_error(e.what() + std::string(" (see arbormesh --help)"));
    return 2;
  }
  set_verbosity(quiet ? Verbosity::quiet : verbose ? Verbosity::verbose : Verbosity::normal);

  try {
    if (c_run->parsed()) {
      if (!run_output_dir.empty()) sets.push_back("output_dir=" + run_output_dir);
      nlohmann::json cfg = load_workflow(workflow, sets);
      if (!run_output_dir.empty()) cfg["output_dir"] = std::filesystem::absolute(run_output_dir).lexically_normal().string();
      RunOptions opt;
      opt.force = force;
      const nlohmann::json rep = run_workflow(cfg, opt);
      log_info("workflow done in " + std::to_string(rep["seconds_total"].get<double>()) + " s; outputs in " +
               cfg["output_dir"].get<std::string>());
    } else if (c_seg->parsed()) {
      if (*o_lower) seg.params.lower = lower;
      if (*o_upper) seg.params.upper = upper;
      for (const auto& s : seg_seeds) seg.params.seeds.push_back(parse_point(s, "--seed"));
      seg.params.largest_component = !no_largest;
      seg.params.fill_holes = !no_fill;
      run_segment(seg);
    } else if (c_surf->parsed()) {
      surf.smooth.method = parse_smoothing_method(smoothing);
      run_surface(surf);
    } else if (c_ph->parsed()) {
      if (ph.output.empty() && ph.truth.empty() && ph.surface.empty() && ph.dicom_dir.empty())
        throw InvalidInput("phantom: nothing to write (give -o, --truth, --surface or --dicom)");
      const std::vector<double> sp = parse_numbers(ph_spacing, "--spacing", "a voxel size X or X,Y,Z");
      if (sp.size() == 1) ph.params.spacing = sp[0];
      else if (sp.size() == 3) ph.params.spacing_xyz = {sp[0], sp[1], sp[2]};
      else throw InvalidInput("--spacing: '" + ph_spacing + "' is not a voxel size X or X,Y,Z");
      ph.params.root_end = parse_phantom_end(ph_root_end, "--root-end");
      run_phantom(ph);
    } else if (c_out->parsed()) {
      if (!inlet.empty()) out.inlet = parse_point(inlet, "--inlet");
      if (!out.tips_only && out.output.empty())
        throw InvalidInput("outlets: -o CAPPED.vtp is required unless --tips-only is given");
      const nlohmann::json report = run_outlets(out);
      if (out.tips_only && out.report.empty()) std::cout << report.dump(2) << std::endl;
    } else if (c_vol->parsed()) {
      vol.formats = parse_volume_formats(formats);
      run_volume(vol);
    } else if (c_demo->parsed()) {
      run_demo(demo_dir);
    }
  } catch (const std::exception& e) {
    print_error(e.what());
    return exit_status_for(e);
  }
  return 0;
}
