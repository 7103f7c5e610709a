#include "workflows/parameters.h"

#include <cmath>
#include <sstream>

#include "core/errors.h"

using nlohmann::json;

namespace arbor {

bool Range::contains(double v) const {
  return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
}

bool Range::bounded() const { return std::isfinite(min) || std::isfinite(max); }

std::string Range::text() const {
  std::ostringstream os;
  auto num = [&](double x) {
    if (std::isinf(x))
      os << (x < 0 ? "-inf" : "inf");
    else
      os << x;
  };
  os << (min_open || std::isinf(min) ? "(" : "[");
  num(min);
  os << ", ";
  num(max);
  os << (max_open || std::isinf(max) ? ")" : "]");
  return os.str();
}

Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }
Range any_value() { return {}; }

const char* stage_command(ParamStage s) {
  switch (s) {
    case ParamStage::segment:
      return "segment";
    case ParamStage::surface:
      return "surface";
    case ParamStage::outlets:
      return "outlets";
    case ParamStage::volume:
      return "volume";
  }
  return "";
}

std::string cli_option_name(const KeySpec& spec) {
  std::string rest = spec.path;
  for (const char* section : {"segmentation.", "surface.", "outlets.", "volume."})
    if (rest.rfind(section, 0) == 0) rest = rest.substr(std::string(section).size());
  for (char& c : rest)
    if (c == '.' || c == '_') c = '-';
  const bool negated =
      spec.type == KeyType::boolean && spec.fallback.is_boolean() && spec.fallback.get<bool>();
  return (negated ? "--no-" : "--") + rest;
}

namespace {

// How a field's C++ type reads and writes as JSON, and the key type it has.
template <class T>
struct Codec;

template <>
struct Codec<double> {
  static constexpr KeyType type = KeyType::number;
  static json to(double v) { return v; }
  static double from(const json& j) { return j.get<double>(); }
};
template <>
struct Codec<int> {
  static constexpr KeyType type = KeyType::integer;
  static json to(int v) { return v; }
  static int from(const json& j) { return j.get<int>(); }
};
template <>
struct Codec<bool> {
  static constexpr KeyType type = KeyType::boolean;
  static json to(bool v) { return v; }
  static bool from(const json& j) { return j.get<bool>(); }
};
template <>
struct Codec<std::string> {
  static constexpr KeyType type = KeyType::string;
  static json to(const std::string& v) { return v; }
  static std::string from(const json& j) { return j.get<std::string>(); }
};
template <>
struct Codec<std::optional<double>> {  // unset = null
  static constexpr KeyType type = KeyType::number;
  static json to(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
  static std::optional<double> from(const json& j) {
    return j.is_null() ? std::nullopt : std::optional<double>(j.get<double>());
  }
};
json point_json(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }
Eigen::Vector3d json_point(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
template <>
struct Codec<std::optional<Eigen::Vector3d>> {  // unset = null
  static constexpr KeyType type = KeyType::point;
  static json to(const std::optional<Eigen::Vector3d>& v) {
    return v ? point_json(*v) : json(nullptr);
  }
  static std::optional<Eigen::Vector3d> from(const json& j) {
    return j.is_null() ? std::nullopt : std::optional<Eigen::Vector3d>(json_point(j));
  }
};
template <>
struct Codec<std::vector<Eigen::Vector3d>> {
  static constexpr KeyType type = KeyType::point_list;
  static json to(const std::vector<Eigen::Vector3d>& v) {
    json a = json::array();
    for (const auto& p : v) a.push_back(point_json(p));
    return a;
  }
  static std::vector<Eigen::Vector3d> from(const json& j) {
    std::vector<Eigen::Vector3d> v;
    for (const auto& p : j) v.push_back(json_point(p));
    return v;
  }
};
// Named choices: the names are those the stage's own parser accepts, and the parser's
// message is the one a bad CLI value gets.
template <>
struct Codec<SmoothingMethod> {
  static constexpr KeyType type = KeyType::string;
  static std::vector<std::string> choices() {
    return {"volume_conserving", "windowed_sinc", "none"};
  }
  static json to(SmoothingMethod m) { return smoothing_method_name(m); }
  static SmoothingMethod from(const json& j) {
    return parse_smoothing_method(j.get<std::string>());
  }
};
template <>
struct Codec<Frame> {
  static constexpr KeyType type = KeyType::string;
  static std::vector<std::string> choices() { return {"lps", "ras"}; }
  static json to(Frame f) { return f == Frame::ras ? "ras" : "lps"; }
  static Frame from(const json& j) { return parse_frame(j.get<std::string>()); }
};
template <>
struct Codec<std::vector<VolumeFormat>> {
  static constexpr KeyType type = KeyType::string_list;
  static std::vector<std::string> choices() { return {"vtu", "msh", "simvascular", "openfoam"}; }
  static json to(const std::vector<VolumeFormat>& v) {
    json a = json::array();
    for (VolumeFormat f : v) a.push_back(volume_format_name(f));
    return a;
  }
  static std::vector<VolumeFormat> from(const json& j) {
    std::string csv;
    for (const auto& f : j) csv += (csv.empty() ? "" : ",") + f.get<std::string>();
    return parse_volume_formats(csv);
  }
};

template <class T, class = void>
struct has_choices : std::false_type {};
template <class T>
struct has_choices<T, std::void_t<decltype(Codec<T>::choices())>> : std::true_type {};

template <class S>
S& config_of(StageConfigs& c);
template <>
SegmentConfig& config_of(StageConfigs& c) {
  return c.segment;
}
template <>
SurfaceConfig& config_of(StageConfigs& c) {
  return c.surface;
}
template <>
OutletsConfig& config_of(StageConfigs& c) {
  return c.outlets;
}
template <>
VolumeConfig& config_of(StageConfigs& c) {
  return c.volume;
}
template <class S>
const S& config_of(const StageConfigs& c) {
  return config_of<S>(const_cast<StageConfigs&>(c));
}

template <class S>
constexpr ParamStage stage_of();
template <>
constexpr ParamStage stage_of<SegmentConfig>() {
  return ParamStage::segment;
}
template <>
constexpr ParamStage stage_of<SurfaceConfig>() {
  return ParamStage::surface;
}
template <>
constexpr ParamStage stage_of<OutletsConfig>() {
  return ParamStage::outlets;
}
template <>
constexpr ParamStage stage_of<VolumeConfig>() {
  return ParamStage::volume;
}

// c.*m1.*m2… (a field of a config, or of a struct inside it; const when c is).
template <class C, class Owner, class M>
auto& follow(C& c, M Owner::*m) {
  return c.*m;
}
template <class C, class Owner, class M, class... Rest>
auto& follow(C& c, M Owner::*m, Rest... rest) {
  return follow(c.*m, rest...);
}

// An entry bound to config Config through the member path `fields`.
template <class Config, class... Fields>
Param bind(std::string key, Range range, std::string unit, std::string doc,
           std::vector<std::string> aliases, Fields... fields) {
  using T = std::decay_t<decltype(follow(std::declval<Config&>(), fields...))>;
  Param p;
  p.stage = stage_of<Config>();
  p.spec.path = std::move(key);
  p.spec.type = Codec<T>::type;
  p.spec.range = range;
  p.spec.unit = std::move(unit);
  p.spec.doc = std::move(doc);
  if constexpr (has_choices<T>::value) p.spec.choices = Codec<T>::choices();
  p.get = [=](const StageConfigs& c) {
    return Codec<T>::to(follow(config_of<Config>(c), fields...));
  };
  p.set = [=](StageConfigs& c, const json& v) {
    follow(config_of<Config>(c), fields...) = Codec<T>::from(v);
  };
  p.spec.fallback = p.get(StageConfigs{});  // the struct's default
  p.cli_names.push_back(cli_option_name(p.spec));
  for (auto& a : aliases) p.cli_names.push_back(std::move(a));
  return p;
}

using Aliases = std::vector<std::string>;

std::vector<Param> make_registry() {
  // One line per parameter: name below the section, field, range, unit, doc[, older CLI names].
  const auto segment = [](std::string name, auto field, Range r, std::string unit, std::string doc,
                          Aliases a = {}) {
    return bind<SegmentConfig>("segmentation." + name, r, unit, doc, a, &SegmentConfig::params,
                               field);
  };
  const auto smooth = [](std::string name, auto field, Range r, std::string unit, std::string doc,
                         Aliases a = {}) {
    return bind<SurfaceConfig>("surface.smoothing." + name, r, unit, doc, a, &SurfaceConfig::smooth,
                               field);
  };
  const auto outlet = [](std::string name, auto field, Range r, std::string unit, std::string doc,
                         Aliases a = {}) {
    return bind<OutletsConfig>("outlets." + name, r, unit, doc, a, &OutletsConfig::params, field);
  };
  const auto volume = [](std::string name, auto field, Range r, std::string unit, std::string doc,
                         Aliases a = {}) {
    return bind<VolumeConfig>("volume." + name, r, unit, doc, a, &VolumeConfig::params, field);
  };
  const auto sizing = [](std::string name, auto field, Range r, std::string unit, std::string doc) {
    return bind<VolumeConfig>("volume." + name, r, unit, doc, {}, &VolumeConfig::params,
                              &VolumeParams::sizing, field);
  };
  const Range all = any_value();
  return {
      // segmentation (arbormesh segment)
      bind<SegmentConfig>("series_uid", all, "",
                          "DICOM series to read (default: the one with most slices)", {},
                          &SegmentConfig::series_uid),
      segment("lower", &SegmentParams::lower, all, "",
              "lower threshold (inclusive); Otsu when no bound is given"),
      segment("upper", &SegmentParams::upper, all, "", "upper threshold (inclusive)"),
      segment("seeds", &SegmentParams::seeds, all, "mm",
              "keep the region connected to these physical points", {"--seed"}),
      segment("largest_component", &SegmentParams::largest_component, all, "",
              "keep the largest connected component"),
      segment("fill_holes", &SegmentParams::fill_holes, all, "",
              "fill cavities not connected to the border"),
      // surface (arbormesh surface)
      bind<SurfaceConfig>("surface.largest_component", all, "",
                          "keep the largest surface component", {}, &SurfaceConfig::extract,
                          &ExtractParams::largest_component),
      smooth("method", &SmoothParams::method, all, "", "smoothing method", {"--smoothing"}),
      smooth("iterations", &SmoothParams::iterations, closed(0, 10000), "", "smoothing sweeps"),
      smooth("relaxation", &SmoothParams::relaxation, closed(1e-6, 1.0), "",
             "smoothing step factor", {"--relaxation"}),
      smooth("passband", &SmoothParams::passband, closed(1e-4, 2.0), "", "windowed_sinc pass band"),
      smooth("undo_crossings", &SmoothParams::undo_crossings, all, "",
             "move vertices back where smoothing made two parts of the surface cross"),
      bind<SurfaceConfig>("surface.open_image_border", all, "",
                          "leave open the faces where the mask meets the image border (vessels "
                          "leaving the field of view within 60 deg of its normal): each is an "
                          "outlet in the border's plane",
                          {}, &SurfaceConfig::open_image_border),
      bind<SurfaceConfig>(
          "surface.frame", all, "",
          "frame of every output coordinate: lps (ITK, as read) or ras (x and y negated)", {},
          &SurfaceConfig::frame),
      // outlets (arbormesh outlets)
      bind<OutletsConfig>("outlets.tips_only", all, "",
                          "identify and report the tips without cutting (stops there)", {},
                          &OutletsConfig::tips_only),
      bind<OutletsConfig>("outlets.inlet", all, "mm",
                          "the outlet nearest this point is the inlet (default: the largest)", {},
                          &OutletsConfig::inlet),
      outlet("min_component_area_share", &OutletParams::min_component_area_share, closed(0, 1), "",
             "components under this share of the largest one's area are left out as islands "
             "(0: keep every component)"),
      outlet("min_radius", &OutletParams::min_tip_radius, closed(0, 1e6), "mm",
             "smallest tip radius (0: only the edge-length bound)"),
      outlet("min_radius_edges", &OutletParams::min_tip_radius_edges, closed(0, 100), "",
             "smallest tip radius in segments of its cut"),
      outlet("min_radius_median_edges", &OutletParams::min_tip_radius_median_edges, closed(0, 100),
             "",
             "on a uniformly sampled surface that is not rough, smallest tip radius in its "
             "median edges"),
      outlet("growth_factor", &OutletParams::growth_factor, open_closed(1.0, 2.0), "",
             "sphere enlargement per growth step"),
      outlet("orthogonality_deg", &OutletParams::orthogonality_deg, closed(0, 90), "deg",
             "minimum angle between a cut plane and the surface", {"--orthogonality"}),
      outlet("steady_orthogonality_deg", &OutletParams::steady_orthogonality_deg,
             closed_open(0, 90), "deg",
             "minimum plane/surface angle for a growth to count as steady (swollen ends, ridged "
             "thin vessels)"),
      outlet("rho_max", &OutletParams::rho_max, open_closed(0, 1), "",
             "largest sigma3/sigma2 of a tube-like cut"),
      outlet("planarity_max", &OutletParams::planarity_max, open_closed(0, 1), "",
             "largest lambda3/lambda2 of a planar rim curve"),
      outlet("max_iterations", &OutletParams::max_iterations, closed(1, 1000), "",
             "sphere-growth iterations per seed"),
      outlet("radius_steady_tol", &OutletParams::radius_steady_tol, open_closed(0, 1), "",
             "relative radius change below which the sphere is steady"),
      outlet("accept_unsteady_before_junction", &OutletParams::accept_unsteady_before_junction, all,
             "",
             "take the last planar orthogonal disc as the tip when the growth reaches a junction "
             "first (short stubs)"),
      outlet("accept_first_disc", &OutletParams::accept_first_disc, all, "",
             "that disc may be the first sphere's (decimated thin vessels)"),
      outlet("grow_when_stalled", &OutletParams::grow_when_stalled, all, "",
             "enlarge a growth whose radius settled without a tip by growth_factor (lumpy ends)"),
      outlet("band_skip_share", &OutletParams::band_skip_share, closed(0, 1), "",
             "share of a rejected tube band, from its core out, whose seeds are skipped"),
      outlet("band_skip_share_umbilic", &OutletParams::band_skip_share_umbilic, closed(0, 1), "",
             "that share for a band vertex as round as an end's cap"),
      outlet("band_umbilic_ratio", &OutletParams::band_umbilic_ratio, closed(0, 1), "",
             "smallest kappa2/kappa1 of a band vertex that counts as round"),
      outlet("coarse_start_edges", &OutletParams::coarse_start_edges, closed(0, 100), "",
             "a failed seed whose 2-ring reaches this many median edges is grown again from a "
             "smaller start (decimated ends; 0: never)"),
      outlet("coarse_start_irc", &OutletParams::coarse_start_irc, open_closed(0, 100), "",
             "that start's reach in the seed's interior radii of curvature"),
      outlet("end_piece_iterations", &OutletParams::end_piece_iterations, closed(0, 1000), "",
             "in its first this many spheres a growth grows on over a hole whose piece of "
             "surface lies within 1.25 radii (a blunt end's far side; 0: never)"),
      outlet("junction_clearance", &OutletParams::junction_clearance, closed(0, 100), "",
             "radii of vessel a cut leaves below it (0: planes are never moved out)"),
      outlet("axis_depth_radii", &OutletParams::axis_depth_radii, closed(0, 10), "",
             "radii of vessel below a cut whose sections' centroids give the tube axis (0: never)"),
      outlet("axis_above_radii", &OutletParams::axis_above_radii, closed(0, 10), "",
             "radii of vessel above a cut whose sections join those below for the axis"),
      outlet("axis_section_tolerance", &OutletParams::axis_section_tolerance, open_closed(0, 1), "",
             "a section counts for the axis while its radius is within this share of the cut's"),
      outlet("axis_ball_radii", &OutletParams::axis_ball_radii, closed(0, 10), "",
             "radii around a cut whose wall normals give a second axis; the plane takes the "
             "mean (0: never)"),
      outlet("axis_passes", &OutletParams::axis_passes, closed(0, 10), "",
             "times a cut plane is aligned with the sections' and the wall's axes (0: never)"),
      outlet("apex_clearance_radii", &OutletParams::apex_clearance_radii, closed(0, 100), "",
             "where its axis is unclear, a cut plane closer than this many radii to its tip's "
             "apex moves down the tube to that depth (0: never)"),
      outlet("apex_clearance_spread_deg", &OutletParams::apex_clearance_spread_deg, closed(0, 180),
             "deg",
             "spread of a cut's rim normal, sections' axis and wall's axis above which its "
             "axis is unclear"),
      outlet("axis_tilt_deg", &OutletParams::axis_tilt_deg, closed(0, 90), "deg",
             "lean of a cut plane on that axis above which the plane takes the axis"),
      outlet("wider_end_ratio", &OutletParams::wider_end_ratio, closed(0, 100), "",
             "a plane with no tube below moves to a section below this many times as wide (a "
             "bump on a vessel's end; 0: never)"),
      outlet("wider_end_roundness", &OutletParams::wider_end_roundness, closed(0, 1), "",
             "how round that wider end's cut must be"),
      outlet("wider_end_turn_deg", &OutletParams::wider_end_turn_deg, closed(0, 180), "deg",
             "how far that wider end's plane must turn from the plane's own (a taper's does "
             "not)"),
      outlet("end_prominence_radii", &OutletParams::end_prominence_radii, closed(0, 100), "",
             "a tip with a second peak this many radii high beyond its cut is refused (0: never)"),
      outlet("dome_neck_ratio", &OutletParams::dome_neck_ratio, closed(0, 100), "",
             "a tip on a dome this many times as wide as its neck is an aneurysm, wall (0: "
             "never)"),
      outlet("dome_neck_length", &OutletParams::dome_neck_length, closed(0, 100), "",
             "... when the vessel it stands on lies within this many of its radii"),
      outlet("refinements", &OutletParams::refinements, closed(0, 100), "",
             "cut-plane refinements"),
      outlet("fine_tune_steps", &OutletParams::fine_tune_steps, closed(0, 100), "",
             "moves of the plane through the AICC beyond it"),
      outlet("seed_curvature_ratio", &OutletParams::seed_curvature_ratio, closed(0, 1), "",
             "a seed needs kappa2 <= ratio * kappa1 (0: every doubly convex vertex)"),
      outlet("seed_deficit_deg", &OutletParams::seed_deficit_deg, closed(0, 360), "deg",
             "a doubly convex vertex with this angle deficit is a seed too (decimated ends; 0: "
             "never)"),
      outlet("refine_coarse_deg", &OutletParams::refine_coarse_deg, closed(0, 180), "deg",
             "split edges where the surface turns more than this between neighbours (0: never)"),
      outlet("refine_coarse_crease_share", &OutletParams::refine_coarse_crease_share,
             open_closed(0, 1), "",
             "share of sharply turning edges around a crease above which it is refined as a "
             "facet of a coarse tube (1: never)"),
      outlet("refine_coarse_long_edge_ratio", &OutletParams::refine_coarse_long_edge_ratio,
             closed(0, 100), "",
             "next to a split edge whose end normals differ by more than 60 deg, also split "
             "edges longer than this times it (0: never)"),
      outlet("refine_needle_length", &OutletParams::refine_needle_length, closed(0, 1000), "",
             "first split needles whose long side exceeds this many median edges (0: never)"),
      outlet("refine_needle_aspect", &OutletParams::refine_needle_aspect, closed(1, 1000), "",
             "a needle's long side is longer than this many of its heights"),
      outlet("search_smoothing_sweeps", &OutletParams::search_smoothing_sweeps, closed(0, 100), "",
             "volume-conserving sweeps of a copy of a rough surface that is searched again "
             "(the cuts are made on the surface as given; 0: never)"),
      outlet("search_smoothing_fold_share", &OutletParams::search_smoothing_fold_share,
             closed(0, 1), "",
             "share of edges joining triangles that face more than 90 deg apart above which "
             "a surface is rough"),
      outlet("search_smoothing_long_edge_share", &OutletParams::search_smoothing_long_edge_share,
             closed(0, 1), "",
             "share of edges longer than 3 median edges up to which a rough surface counts as "
             "uniformly sampled (and is smoothed for the search)"),
      outlet("search_smoothing_max_splits", &OutletParams::search_smoothing_max_splits,
             closed(0, 100), "",
             "edges split per triangle by the smoothed copy's refinement above which the copy is "
             "too coarse to search (the surface is searched as given)"),
      outlet("search_smoothing_rewall_radii", &OutletParams::search_smoothing_rewall_radii,
             closed(0, 100), "",
             "radii around a cut of that search that fails on the surface as given within which "
             "the wall is taken from the smoothed copy for one more try (0: never)"),
      outlet("smooth_cut_normals", &OutletParams::smooth_cut_normals, all, "",
             "along cuts and rims use fitted vertex normals, not facet normals"),
      outlet("detect_flat_ends", &OutletParams::detect_flat_ends, all, "",
             "also take planar (image-border) ends as tips"),
      outlet("flat_face_angle_deg", &OutletParams::flat_face_angle_deg, closed(0, 90), "deg",
             "largest angle between neighbouring normals inside a flat end face"),
      outlet("flat_rim_angle_deg", &OutletParams::flat_rim_angle_deg, closed(0, 180), "deg",
             "minimum angle between a flat end face and the wall next to its rim"),
      outlet("small_flat_rim_deg", &OutletParams::small_flat_rim_deg, closed(0, 180), "deg",
             "the same for a flat end under 3 median edges in radius (0: no small flat ends)"),
      outlet("small_flat_face_deg", &OutletParams::small_flat_face_deg, closed(0, 90), "deg",
             "largest angle between neighbouring normals inside a small flat end face"),
      outlet("oblique_flat_end_deg", &OutletParams::oblique_flat_end_deg, closed(0, 89), "deg",
             "largest lean of a flat end's face from its vessel's section, for a vessel "
             "leaving the image aslant (0: none)"),
      outlet("border_face_share", &OutletParams::border_face_share, closed(0, 1), "",
             "a face on the image border with no orthogonal cut behind it is the end itself, "
             "in its plane, where no tip reaches it and it spans this share of the section "
             "below it across, half that on a side several faces share (0: never)"),
      bind<OutletsConfig>("threads", closed(0, 1024), "",
                          "threads for the parallel stages (0: all cores)", {},
                          &OutletsConfig::params, &OutletParams::threads),
      // volume (arbormesh volume)
      volume("edge_length", &VolumeParams::edge_length, closed(0, 1e6), "mm",
             "uniform target edge length (0: sized from the local vessel radius)"),
      sizing("cells_per_radius", &SizingParams::cells_per_radius, closed(0.1, 100), "",
             "edges per local vessel radius: h = r / cells_per_radius"),
      sizing("min_edge", &SizingParams::min_edge, closed(0, 1e6), "mm",
             "smallest radius-sized edge length (0: no bound)"),
      sizing("max_edge", &SizingParams::max_edge, closed(0, 1e6), "mm",
             "largest radius-sized edge length (0: no bound)"),
      sizing("gradation", &SizingParams::gradation, open_closed(0, 1e6), "mm/mm",
             "growth of the edge length per mm along the surface"),
      volume("remesh", &VolumeParams::remesh, all, "",
             "remesh the wall to the size before TetGen (caps kept as they are)"),
      volume("max_tets", &VolumeParams::max_tets, closed(1, 1e12), "",
             "warn before meshing when more tets than this are expected"),
      volume("radius_edge", &VolumeParams::radius_edge, closed(1.0, 10.0), "",
             "TetGen radius-edge bound"),
      volume("min_dihedral", &VolumeParams::min_dihedral_deg, closed(0, 30), "deg",
             "TetGen dihedral target"),
      volume("optimize_level", &VolumeParams::optimize_level, closed(0, 9), "",
             "TetGen -O optimisation level"),
      volume("optimize_max_dihedral_deg", &VolumeParams::optimize_max_dihedral_deg, closed(90, 180),
             "deg", "TetGen -o/ bound: tets with a larger dihedral angle are optimised"),
      volume("preserve_surface", &VolumeParams::preserve_surface, all, "",
             "keep the surface triangulation (TetGen -Y)"),
      bind<VolumeConfig>("volume.formats", all, "", "volume mesh formats", {},
                         &VolumeConfig::formats),
  };
}

}  // namespace

const std::vector<Param>& parameter_registry() {
  static const std::vector<Param> registry = make_registry();
  return registry;
}

const Param* find_param(const std::string& key) {
  for (const Param& p : parameter_registry())
    if (p.spec.path == key) return &p;
  return nullptr;
}

void apply_parameters(const json& config, StageConfigs& configs) {
  for (const Param& p : parameter_registry())
    p.set(configs, config.at(json::json_pointer("/" + [&] {
      std::string s = p.spec.path;
      for (char& c : s)
        if (c == '.') c = '/';
      return s;
    }())));
}

}  // namespace arbor
