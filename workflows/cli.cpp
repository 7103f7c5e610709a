#include "workflows/cli.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "core/errors.h"
#include "core/log.h"
#include "workflows/config.h"
#include "workflows/runner.h"
#include "workflows/version.h"

namespace arbor {
namespace {

// Comma-separated numbers; InvalidInput "<option>: '<text>' is not <what>" otherwise.
std::vector<double> parse_numbers(const std::string& text, const std::string& option,
                                  const std::string& what) {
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

nlohmann::json parse_point(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option, "a point X,Y,Z");
  if (v.size() != 3) throw InvalidInput(option + ": '" + text + "' is not a point X,Y,Z");
  return nlohmann::json::array({v[0], v[1], v[2]});
}

// "a,,b" -> {"a", "", "b"} (every piece kept, so the stage's parser sees the text as given).
std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == ',')
      parts.emplace_back();
    else
      parts.back() += c;
  }
  return parts;
}

// The text of a default as `--help` shows it.
std::string default_text(const KeySpec& k) {
  const nlohmann::json& f = k.fallback;
  if (f.is_string()) return f.get<std::string>();
  if (k.type == KeyType::string_list) {
    std::string s;
    for (const auto& x : f) s += (s.empty() ? "" : ",") + x.get<std::string>();
    return s;
  }
  if (k.type == KeyType::point_list) return "";
  return f.dump();
}

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::integer:
      return "INT";
    case KeyType::number:
      return "FLOAT";
    case KeyType::point:
      return "X,Y,Z";
    case KeyType::point_list:
      return "X,Y,Z";
    case KeyType::string_list:
      return "A,B,...";
    default:
      return "TEXT";
  }
}

// One registry parameter's CLI option and the text it received.
struct RegistryOption {
  const Param* param = nullptr;
  CLI::Option* option = nullptr;
  std::string text;                // the value given (one-valued options)
  std::vector<std::string> texts;  // the values given (a list of points: repeatable)
};

// The CLI11 app over a request: building it binds every option to `r`.
class CommandLine {
 public:
  explicit CommandLine(CliRequest& r) : r_(r) {
    app.require_subcommand(1);
    app.set_version_flag("--version", "arbormesh " + version());
    add_verbosity(app);

    c_run = app.add_subcommand("run", "run a YAML workflow: image in, labelled CFD mesh out");
    c_run->add_option("WORKFLOW", r.workflow, "workflow file (.yaml)")->required();
    c_run->add_option("--output-dir", r.output_dir, "override output_dir");
    c_run->add_option("--set", r.sets,
                      "override a key: --set surface.smoothing.iterations=30 (repeatable)");
    c_run->add_flag("--force", r.force,
                    "re-run every stage, even those whose inputs and settings are unchanged");
    c_run->footer(workflow_keys_help());

    SegmentConfig& seg = r.stages.segment;
    c_seg = app.add_subcommand("segment", "threshold an image into a binary mask");
    c_seg
        ->add_option("IMAGE", seg.input,
                     "image file (.nii, .nii.gz, .nrrd, .mha, .mhd) or DICOM folder")
        ->required();
    c_seg->add_option("-o,--output", seg.output, "mask file to write (.nii.gz)")->required();
    add_registry_options(c_seg, ParamStage::segment);

    SurfaceConfig& surf = r.stages.surface;
    c_surf = app.add_subcommand(
        "surface",
        "mask -> smoothed triangle surface (open where the mask meets the image border)");
    c_surf->add_option("MASK", surf.input, "mask image")->required();
    c_surf
        ->add_option("-o,--output", surf.output, "surface to write (.vtp, .stl, .vtk, .obj, .ply)")
        ->required();
    add_registry_options(c_surf, ParamStage::surface);

    add_phantom();

    OutletsConfig& out = r.stages.outlets;
    c_out =
        app.add_subcommand("outlets", "find the tips, cut them orthogonally, cap and label them");
    c_out->add_option("SURFACE", out.input, "closed surface (.vtp, .stl, .vtk, .obj, .ply)")
        ->required();
    c_out->add_option("-o,--output", out.output,
                      "capped surface to write (.vtp with CellEntityIds; .stl without)");
    c_out->add_option("--report", out.report,
                      "outlet report JSON (default with --tips-only: stdout)");
    c_out->add_option("--split-caps", out.split_caps_dir,
                      "also write one .vtp per cap into this folder");
    add_registry_options(c_out, ParamStage::outlets);

    VolumeConfig& vol = r.stages.volume;
    c_vol =
        app.add_subcommand("volume", "tetrahedral mesh of a capped surface, boundary faces tagged");
    c_vol
        ->add_option("CAPPED", vol.input,
                     "capped surface with CellEntityIds (from `arbormesh outlets`)")
        ->required();
    c_vol->add_option("-o,--output", vol.output_dir, "output folder")->required();
    // In a workflow the inlet's id comes from the outlets stage, so this is no workflow key.
    c_vol
        ->add_option("--inlet-id", vol.inlet_id,
                     "surface id named inlet in msh / SimVascular outputs")
        ->capture_default_str();
    add_registry_options(c_vol, ParamStage::volume);

    c_demo = app.add_subcommand("demo", "built-in phantom through every stage; outputs in DIR");
    c_demo->add_option("DIR", r.demo_dir, "output folder")->capture_default_str();
    for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; })) add_verbosity(*c);
  }

  // After app.parse: the registry options' values into the configs, the phantom's
  // compound options, the command. Throws InvalidInput naming the option.
  void finish(int argc, const char* const* argv) {
    for (RegistryOption& o : options_) {
      if (o.option->count() == 0) continue;
      const KeySpec& k = o.param->spec;
      const std::string name = typed_name(o, argc, argv);
      nlohmann::json v;
      switch (k.type) {
        case KeyType::boolean:
          v = !k.fallback.get<bool>();
          break;
        case KeyType::number:
        case KeyType::integer:
          v = parse_option_value(k, o.text, name);
          break;
        case KeyType::point:
          v = parse_point(o.text, name);
          break;
        case KeyType::point_list:
          v = nlohmann::json::array();
          for (const auto& t : o.texts) v.push_back(parse_point(t, name));
          break;
        case KeyType::string_list:
          v = nlohmann::json::array();
          for (const auto& t : split_commas(o.text)) v.push_back(t);
          break;
        default:
          v = o.text;
      }
      o.param->set(r_.stages, v);
    }
    if (c_run->parsed()) r_.command = CliCommand::run;
    if (c_seg->parsed()) r_.command = CliCommand::segment;
    if (c_surf->parsed()) r_.command = CliCommand::surface;
    if (c_out->parsed()) r_.command = CliCommand::outlets;
    if (c_vol->parsed()) r_.command = CliCommand::volume;
    if (c_demo->parsed()) r_.command = CliCommand::demo;
    if (c_ph->parsed()) {
      r_.command = CliCommand::phantom;
      PhantomConfig& ph = r_.phantom;
      if (ph.output.empty() && ph.truth.empty() && ph.surface.empty() && ph.dicom_dir.empty())
        throw InvalidInput("phantom: nothing to write (give -o, --truth, --surface or --dicom)");
      const std::vector<double> sp =
          parse_numbers(ph_spacing_, "--spacing", "a voxel size X or X,Y,Z");
      if (sp.size() == 1)
        ph.params.spacing = sp[0];
      else if (sp.size() == 3)
        ph.params.spacing_xyz = {sp[0], sp[1], sp[2]};
      else
        throw InvalidInput("--spacing: '" + ph_spacing_ + "' is not a voxel size X or X,Y,Z");
      ph.params.root_end = parse_phantom_end(ph_root_end_, "--root-end");
    }
  }

  CLI::App app{"arbormesh " + version() +
               ": image of a vessel or airway tree -> labelled CFD mesh, headless"};
  CLI::App *c_run = nullptr, *c_seg = nullptr, *c_surf = nullptr, *c_ph = nullptr, *c_out = nullptr,
           *c_vol = nullptr, *c_demo = nullptr;

 private:
  // Accepted before the command word and after it (`arbormesh outlets S --quiet`).
  void add_verbosity(CLI::App& a) {
    a.add_flag("-q,--quiet", r_.quiet, "no progress lines on stderr");
    a.add_flag("-v,--verbose", r_.verbose, "more detail on stderr");
  }

  void add_registry_options(CLI::App* c, ParamStage stage) {
    for (const Param& p : parameter_registry()) {
      if (p.stage != stage) continue;
      const KeySpec& k = p.spec;
      std::string names;
      for (const auto& n : p.cli_names) names += (names.empty() ? "" : ",") + n;
      std::string doc = k.doc + (k.unit.empty() ? "" : " (" + k.unit + ")");
      for (size_t i = 0; i < k.choices.size(); ++i) doc += (i ? "|" : ": ") + k.choices[i];
      if ((k.type == KeyType::number || k.type == KeyType::integer) && k.range.bounded())
        doc += "; range " + k.range.text();
      doc += "; YAML " + k.path;
      options_.push_back({&p, nullptr, {}, {}});
      RegistryOption& o = options_.back();
      if (k.type == KeyType::boolean) {
        const bool negated = p.cli_names.front().rfind("--no-", 0) == 0;
        o.option = c->add_flag(names)->description((negated ? "turn off: " : "") + doc);
      } else {
        o.option = k.type == KeyType::point_list ? c->add_option(names, o.texts, doc)
                                                 : c->add_option(names, o.text, doc);
        o.option->type_name(type_name(k.type));
        const std::string d = default_text(k);
        if (!k.fallback.is_null() && !d.empty()) o.option->default_str(d);
      }
    }
  }

  // The spelling of the option on the command line (messages name what the user typed).
  static std::string typed_name(const RegistryOption& o, int argc, const char* const* argv) {
    for (int i = argc - 1; i > 0; --i)
      for (const std::string& n : o.param->cli_names) {
        const size_t len = n.size();
        if (std::strncmp(argv[i], n.c_str(), len) == 0 &&
            (argv[i][len] == '\0' || argv[i][len] == '='))
          return n;
      }
    return o.param->cli_names.front();
  }

  void add_phantom() {
    PhantomConfig& ph = r_.phantom;
    c_ph =
        app.add_subcommand("phantom", "synthetic tree image with known tips (for tests and demos)");
    c_ph->add_option("-o,--output", ph.output, "image to write (.nii.gz, .mha, .nrrd)");
    c_ph->add_option("--truth", ph.truth, "write the tips truth as JSON");
    c_ph->add_option("--surface", ph.surface, "write an analytic-quality surface (.vtp, .stl)");
    c_ph->add_option("--dicom", ph.dicom_dir,
                     "also write the grayscale image as a DICOM series folder");
    c_ph->add_flag("--binary", ph.binary, "write the binary mask instead of a CT-like image");
    c_ph->add_option("--seed", ph.params.seed, "random seed")->capture_default_str();
    c_ph->add_option("--generations", ph.params.generations, "bifurcation levels")
        ->capture_default_str();
    c_ph->add_option("--root-radius", ph.params.root_radius, "root radius in mm")
        ->capture_default_str();
    c_ph->add_option("--min-radius", ph.params.min_radius, "stop branching below this radius (mm)")
        ->capture_default_str();
    c_ph->add_option("--asymmetry", ph.params.asymmetry,
                     "unequal split of the children (0 = equal)")
        ->capture_default_str();
    c_ph->add_option("--branch-angle", ph.params.branch_angle_deg,
                     "half-angle between children (deg)")
        ->capture_default_str();
    c_ph->add_option("--curvature", ph.params.curvature, "bending of segments (0 = straight)")
        ->capture_default_str();
    c_ph->add_option("--spacing", ph_spacing_,
                     "voxel size in mm: X, or X,Y,Z for anisotropic voxels")
        ->capture_default_str();
    c_ph->add_option("--length-factor", ph.params.length_factor, "segment length / its radius")
        ->capture_default_str();
    c_ph->add_option("--noise", ph.params.noise_sigma,
                     "Gaussian noise sigma of the grayscale image")
        ->capture_default_str();
    c_ph->add_flag("--cut-root", ph.params.cut_root_at_border,
                   "the root runs into the image border (flat end)");
    c_ph->add_option("--stub-share", ph.params.stub_share,
                     "share of the leaves made short stubs (0..1)")
        ->capture_default_str();
    c_ph->add_option("--stub-min-radii", ph.params.stub_min_radii,
                     "a stub's apex lies at least this many radii beyond its base")
        ->capture_default_str();
    c_ph->add_option("--stub-max-radii", ph.params.stub_max_radii, "... and at most this many")
        ->capture_default_str();
    c_ph->add_option("--stub-taper-share", ph.params.stub_taper_share,
                     "share of the stubs that taper (0..1)")
        ->capture_default_str();
    c_ph->add_option("--stub-taper", ph.params.stub_taper,
                     "a tapered stub ends at U[this, 1) x its start radius")
        ->capture_default_str();
    c_ph->add_option("--flat-end-share", ph.params.flat_end_share,
                     "share of the leaves cut flat: plain, flared or bulbous (0..1)")
        ->capture_default_str();
    c_ph->add_option("--flare-ratio", ph.params.flare_ratio,
                     "a flared end widens to this x r over its last 2 r")
        ->capture_default_str();
    c_ph->add_option("--bulb-ratio", ph.params.bulb_ratio,
                     "a bulbous end swells to this x r, ends at ~1.25 r")
        ->capture_default_str();
    c_ph->add_option("--root-end", ph_root_end_, "root end: round | flat | flared | bulbous")
        ->capture_default_str();
    c_ph->add_option("--label-noise", ph.params.label_noise,
                     "--binary: probability that a boundary voxel flips (0..0.5)")
        ->capture_default_str();
  }

  CliRequest& r_;
  std::deque<RegistryOption> options_;  // stable addresses: CLI11 holds their `texts`
  std::string ph_spacing_ = "0.25", ph_root_end_ = "round";
};

}  // namespace

void print_cli_error(const std::string& msg) {
  std::stringstream ss(msg);
  for (std::string line; std::getline(ss, line);)
    std::fprintf(stderr, "arbormesh: error: %s\n", line.c_str());
}

int parse_command_line(int argc, const char* const* argv, CliRequest& request) {
  CommandLine cl(request);
  try {
    cl.app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cl.app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cl.app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cl.app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A first word that names no command: say so (CLI11 only says a command is required).
    // (The options before the command are flags, so the first other word is the command.)
    int first = 1;
    while (first < argc && argv[first][0] == '-') ++first;
    if (first < argc &&
        cl.app.get_subcommands([&](CLI::App* c) { return c->get_name() == argv[first]; }).empty()) {
      print_cli_error(std::string("unknown command '") + argv[first] + "' (see arbormesh --help)");
      return 2;
    }
    print_cli_error(e.what() + std::string(" (see arbormesh --help)"));
    return 2;
  }
  try {
    cl.finish(argc, argv);
  } catch (const std::exception& e) {
    print_cli_error(e.what());
    return exit_status_for(e);
  }
  return -1;
}

std::string command_help(const std::string& command) {
  CliRequest r;
  CommandLine cl(r);
  if (command.empty()) return cl.app.help();
  return cl.app.get_subcommand(command)->help();
}

int run_command_line(const CliRequest& r) {
  set_verbosity(r.quiet ? Verbosity::quiet : r.verbose ? Verbosity::verbose : Verbosity::normal);
  try {
    switch (r.command) {
      case CliCommand::run: {
        std::vector<std::string> sets = r.sets;
        if (!r.output_dir.empty()) sets.push_back("output_dir=" + r.output_dir);
        nlohmann::json cfg = load_workflow(r.workflow, sets);
        if (!r.output_dir.empty())
          cfg["output_dir"] = std::filesystem::absolute(r.output_dir).lexically_normal().string();
        RunOptions opt;
        opt.force = r.force;
        const nlohmann::json rep = run_workflow(cfg, opt);
        log_info("workflow done in " + std::to_string(rep["seconds_total"].get<double>()) +
                 " s; outputs in " + cfg["output_dir"].get<std::string>());
        break;
      }
      case CliCommand::segment:
        run_segment(r.stages.segment);
        break;
      case CliCommand::surface:
        run_surface(r.stages.surface);
        break;
      case CliCommand::phantom:
        run_phantom(r.phantom);
        break;
      case CliCommand::outlets: {
        const OutletsConfig& out = r.stages.outlets;
        if (!out.tips_only && out.output.empty())
          throw InvalidInput("outlets: -o CAPPED.vtp is required unless --tips-only is given");
        const nlohmann::json report = run_outlets(out);
        if (out.tips_only && out.report.empty()) std::cout << report.dump(2) << std::endl;
        break;
      }
      case CliCommand::volume:
        run_volume(r.stages.volume);
        break;
      case CliCommand::demo:
        run_demo(r.demo_dir);
        break;
      case CliCommand::none:
        break;
    }
  } catch (const std::exception& e) {
    print_cli_error(e.what());
    return exit_status_for(e);
  }
  return 0;
}

}  // namespace arbor
