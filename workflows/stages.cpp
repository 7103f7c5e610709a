#include "workflows/stages.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "checks/self_intersection.h"
#include "core/atomic_file.h"
#include "core/components.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/mesh_check.h"
#include "core/orientation.h"
#include "core/select.h"
#include "outlets/outlet_stage.h"
#include "phantoms/phantom_label_noise.h"
#include "segmentation/image_io.h"
#include "surface/frame.h"
#include "surface/mesh_io.h"
#include "volume/mesh_volume.h"
#include "volume/quality.h"
#include "volume/write_gmsh.h"
#include "volume/write_openfoam.h"
#include "volume/write_simvascular.h"
#include "volume/write_vtu.h"
#include "workflows/image_border.h"

namespace fs = std::filesystem;

namespace arbor {

void check_in_out(const std::string& input, const std::string& output, const std::string& option) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw IoError(input + ": no such file or folder");
  if (output.empty()) throw InvalidInput(option + ": an output path is required");
  if (fs::exists(output, ec) && fs::equivalent(input, output, ec))
    throw InvalidInput(output + ": the output would overwrite the input (" + option + ")");
}

nlohmann::json run_segment(const SegmentConfig& cfg, StageHandoff* handoff) {
  check_in_out(cfg.input, cfg.output, "-o");
  StageLog log("segment " + cfg.input);
  const GrayImage image = read_image(cfg.input, cfg.series_uid);
  SegmentResult r = segment(image, cfg.params);
  write_mask(r.mask, cfg.output);
  if (handoff) {
    // The voxels are stored as they are (uint8); the geometry as the file stores it
    // (NIfTI: float32), read back from its header.
    handoff->mask = std::move(r.mask);
    handoff->mask->geometry = read_image_geometry(cfg.output);
  }
  const double seconds =
      log.finish(std::to_string(r.voxels) + " voxels in [" + std::to_string(r.lower) + ", " +
                 std::to_string(r.upper) + "]" + (r.otsu ? " (Otsu)" : ""));
  return {{"voxels", r.voxels},
          {"lower", r.lower},
          {"upper", r.upper},
          {"otsu", r.otsu},
          {"image_size", image.geometry.size},
          {"output", cfg.output},
          {"seconds", seconds}};
}

static nlohmann::json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// The handoff's field when it is set (moved out of it), else `read(path)`.
template <class T, class Read>
T take_or_read(std::optional<T>* held, const std::string& path, Read read) {
  if (held && *held) {
    T value = std::move(**held);
    held->reset();
    return value;
  }
  return read(path);
}

nlohmann::json run_surface(const SurfaceConfig& cfg, StageHandoff* handoff) {
  check_in_out(cfg.input, cfg.output, "-o");
  StageLog log("surface " + cfg.input);
  const MaskImage mask = take_or_read(handoff ? &handoff->mask : nullptr, cfg.input,
                                      [](const std::string& f) { return read_mask(f); });
  Stopwatch clock;
  std::vector<ComponentSize> left_out;
  TriMesh mesh = extract_surface(mask, cfg.extract, &left_out);
  const double t_extract = clock.seconds();
  clock.restart();
  const MeshReport before = check_mesh(mesh, "marching cubes of " + cfg.input);
  nlohmann::json left_json = nlohmann::json::array();
  if (!left_out.empty()) {
    // Said, not dropped in silence: a label may hold a second tree besides specks.
    std::vector<Vec3> at;
    for (const ComponentSize& c : left_out) at.push_back(c.centroid);
    convert_frame(at, Frame::lps, cfg.frame);
    std::ostringstream os;
    os.precision(3);
    os << "surface " << cfg.input << ": the largest of its " << left_out.size() + 1
       << " components kept (surface.largest_component), " << left_out.size() << " left out: ";
    for (size_t k = 0; k < left_out.size(); ++k) {
      const ComponentSize& c = left_out[k];
      left_json.push_back(
          {{"center", vec_json(at[k])}, {"area_mm2", c.area}, {"triangles", c.triangles}});
      if (k < 5)
        os << (k ? "; " : "") << "at (" << at[k].x() << ", " << at[k].y() << ", " << at[k].z()
           << ") mm, " << 100.0 * c.area / before.area << " % of its area";
    }
    if (left_out.size() > 5) os << "; and " << left_out.size() - 5 << " smaller";
    log_warning(os.str());
  }
  BorderFaces faces;
  if (cfg.open_image_border) faces = find_image_border_faces(mesh, mask);
  const SmoothSummary smoothed =
      smooth_surface(mesh, cfg.smooth, cfg.open_image_border ? &faces.pinned : nullptr);
  const double t_smooth = clock.seconds();
  const MeshReport after = check_mesh(mesh, "smoothed surface of " + cfg.input);
  // undo_crossings ends with a surface free of crossings (or throws); otherwise test here.
  const bool smoothing_checked = cfg.smooth.undo_crossings &&
                                 cfg.smooth.method != SmoothingMethod::none &&
                                 cfg.smooth.iterations > 0;
  const bool crossing_free = smoothing_checked || !find_self_intersection(mesh).found;
  if (!crossing_free)
    log_warning("surface " + cfg.input +
                ": the surface crosses itself (the volume stage will refuse it)");
  // Without largest_component every component is kept (the outlet stage leaves out the
  // islands among them); each must enclose its own volume: a cavity's surface faces in.
  if (!after.closed || (cfg.extract.largest_component && after.components != 1))
    throw StageError("surface " + cfg.input +
                     ": extracted surface is not one closed outward component");
  if (!after.outward)
    throw StageError("surface " + cfg.input + ": a component of the extracted surface faces " +
                     "inward (the surface of a cavity inside the mask: fill its holes)");
  BorderOpening border;
  if (cfg.open_image_border) {
    border = open_image_border(mesh, faces);
    mesh = std::move(border.mesh);
    if (border.faces > 0) {
      std::ostringstream os;
      os.precision(3);
      os << "surface " << cfg.input << ": " << border.opened << " of " << border.faces
         << " faces on the image border left open, each an outlet (surface.open_image_border)";
      if (border.opened > 0) {
        double lo = 90, hi = 0;
        for (int32_t f : border.opened_faces)
          lo = std::min(lo, faces.lean_deg[f]), hi = std::max(hi, faces.lean_deg[f]);
        os << "; their vessels lean " << lo << "-" << hi << " deg from its normal";
      }
      log_info(os.str());
    }
    for (const std::string& k : border.kept)
      log_info("surface " + cfg.input + ": " + k + "; kept closed");
  }
  convert_frame(mesh.points, Frame::lps, cfg.frame);  // the image gives LPS
  const ScopedOutputFrame frame(cfg.frame);
  write_surface(mesh, cfg.output);
  if (handoff) {
    handoff->surface = merge_coincident_points(std::move(mesh));  // as read_surface gives it
    handoff->frame = cfg.frame;
  }
  const double seconds = log.finish(std::to_string(after.triangles) + " triangles, volume " +
                                    std::to_string(after.volume) + " mm3");
  // The figures of the closed surface, before its faces on the image border were opened.
  return {{"triangles", after.triangles},
          {"image_border_faces", border.faces},
          {"image_border_faces_opened", border.opened},
          {"vertices", after.vertices},
          {"volume_mm3", after.volume},
          {"volume_before_smoothing_mm3", before.volume},
          {"area_mm2", after.area},
          {"seconds_extract", t_extract},
          {"seconds_smooth", t_smooth},
          // Smoothing never leaves two parts of the surface crossing (undo_crossings).
          {"crossings_after_smoothing", smoothed.crossings.crossings},
          {"vertices_restored", smoothed.crossings.vertices_restored},
          {"crossing_free", crossing_free},
          {"components_left_out", left_json},
          {"output", cfg.output},
          {"seconds", seconds}};
}

nlohmann::json run_phantom(const PhantomConfig& cfg) {
  StageLog log("phantom");
  const PhantomTree tree = make_phantom_tree(cfg.params);
  const Eigen::Vector3d spacing = phantom_spacing(cfg.params);
  const ImageGeometry geo = phantom_geometry(tree, spacing);
  nlohmann::json out = {{"tips", tree.tips.size()}, {"image_size", geo.size}};
  if (cfg.params.label_noise > 0 && (cfg.output.empty() || !cfg.binary))
    log_warning("phantom: label noise applies to the binary mask (-o with --binary) only");
  if (!cfg.output.empty()) {
    if (cfg.binary) {
      MaskImage mask = rasterize_mask(tree, geo);
      if (cfg.params.label_noise > 0) {
        const LabelNoiseSummary n = add_label_noise(mask, cfg.params.label_noise, cfg.params.seed);
        out["label_noise"] = {{"boundary", n.boundary},
                              {"removed", n.removed},
                              {"added", n.added},
                              {"refused", n.refused}};
      }
      write_mask(mask, cfg.output);
    } else {
      write_image(rasterize_gray(tree, geo, cfg.params), cfg.output);
    }
    out["image"] = cfg.output;
  }
  if (!cfg.dicom_dir.empty()) {
    write_dicom_series(rasterize_gray(tree, geo, cfg.params), cfg.dicom_dir);
    out["dicom"] = cfg.dicom_dir;
  }
  if (!cfg.truth.empty()) {
    write_text_file(cfg.truth, phantom_truth_json(tree).dump(2) + "\n");
    out["truth"] = cfg.truth;
  }
  if (!cfg.surface.empty()) {
    // Finer than the image so the surface is close to the analytic one.
    const ImageGeometry fine = phantom_geometry(tree, Eigen::Vector3d(0.5 * spacing));
    TriMesh mesh = extract_isosurface(signed_distance_field(tree, fine), 0.0);
    write_surface(mesh, cfg.surface);
    out["surface"] = cfg.surface;
    out["surface_triangles"] = mesh.num_triangles();
  }
  out["seconds"] =
      log.finish(std::to_string(tree.tips.size()) + " tips, " + std::to_string(geo.size[0]) + "x" +
                 std::to_string(geo.size[1]) + "x" + std::to_string(geo.size[2]) + " voxels");
  return out;
}

namespace {
// `threads` > 0 limits every parallel loop of the stage (also those in core/ and the
// capping checks, which have no thread parameter), restored on exit.
struct ThreadLimit {
  int saved = omp_get_max_threads();
  explicit ThreadLimit(int threads) {
    if (threads > 0) omp_set_num_threads(threads);
  }
  ~ThreadLimit() { omp_set_num_threads(saved); }
};
}  // namespace

nlohmann::json run_outlets(const OutletsConfig& cfg, StageHandoff* handoff) {
  const ThreadLimit limit(cfg.params.threads);
  if (!cfg.tips_only) check_in_out(cfg.input, cfg.output, "-o");
  if (!cfg.report.empty()) check_in_out(cfg.input, cfg.report, "--report");
  if (cfg.tips_only && !fs::exists(cfg.input))
    throw IoError(cfg.input + ": no such file or folder");
  StageLog log(std::string(cfg.tips_only ? "outlets (tips only) " : "outlets ") + cfg.input);
  Stopwatch total;
  OutletStageParams sp;
  sp.find = cfg.params;
  sp.tips_only = cfg.tips_only;
  sp.inlet = cfg.inlet;
  Stopwatch clock;
  TriMesh input = take_or_read(handoff ? &handoff->surface : nullptr, cfg.input,
                               [](const std::string& f) { return read_surface(f); });
  if (handoff) handoff->frame.reset();
  const double t_read = clock.seconds();
  OutletStageResult res = find_and_cap_outlets(std::move(input), sp, cfg.input);
  const TriMesh& mesh = res.searched;
  const OutletResult& found = res.found;
  const CutPlan& plan = res.plan;
  const std::vector<OpenEnd>& open_ends = res.open_ends;

  nlohmann::json report = {{"format", "arbormesh.outlets/1"},
                           {"input",
                            {{"path", cfg.input},
                             {"vertices", mesh.num_vertices()},
                             {"triangles", mesh.num_triangles()}}},
                           {"wall_id", 1}};
  // Components left out as islands (OutletParams::min_component_area_share), largest first.
  nlohmann::json islands = nlohmann::json::array();
  for (const ComponentSize& s : res.islands)
    islands.push_back(
        {{"center", vec_json(s.centroid)}, {"area", s.area}, {"triangles", s.triangles}});
  report["input"]["components_left_out"] = islands;
  nlohmann::json timings = {
      {"prepare", found.timings.prepare}, {"curvature", found.timings.curvature},
      {"seeds", found.timings.seeds},     {"flat_ends", found.timings.flat_ends},
      {"growth", found.timings.growth},   {"read", t_read},
      {"check_input", res.seconds_check}, {"refine", res.seconds_refine},
      {"find", found.timings.total},      {"plan", res.seconds_plan}};
  double min_plane_angle = 90.0;
  for (const Tip& t : found.tips) min_plane_angle = std::min(min_plane_angle, t.min_angle_deg);
  nlohmann::json outlets = nlohmann::json::array();
  if (cfg.tips_only) {
    // The open ends, then the tips ordered by radius (largest first), without those at a
    // cap or an open end; the inlet is the largest or the nearest.
    const size_t inlet = inlet_cut(plan, cfg.inlet);
    for (size_t i = 0; i < plan.cuts.size(); ++i) {
      const CutPlane& c = plan.cuts[i];
      const int32_t t = plan.tip_of_cut[i];
      outlets.push_back({{"id", static_cast<int>(i) + 2},
                         {"role", i == inlet ? "inlet" : "outlet"},
                         {"kind", t >= 0 ? "tip" : "open_end"},
                         {"center", vec_json(c.point)},
                         {"normal", vec_json(c.normal.normalized())},
                         {"radius", c.radius}});
      if (t >= 0) outlets.back()["min_plane_surface_angle_deg"] = found.tips[t].min_angle_deg;
    }
    report["summary"] = {{"n_outlets", plan.cuts.size()},
                         {"n_open_ends", open_ends.size()},
                         {"min_plane_surface_angle_deg", min_plane_angle}};
  } else {
    const CappedSurface& capped = res.capped;
    const size_t n_old_caps = static_cast<size_t>(res.caps_of_input);
    const size_t n_cut = capped.outlets.size() - n_old_caps;
    nlohmann::json rejected = nlohmann::json::array();
    for (const RejectedCut& r : capped.rejected) {
      rejected.push_back({{"center", vec_json(r.center)},
                          {"radius", r.radius},
                          {"reason", r.reason},
                          {"tries", r.tries}});
    }
    timings["truncation"] = capped.seconds_truncation;
    timings["capping"] = capped.seconds_capping;
    timings["checks"] = capped.seconds_checks;
    for (const OutletInfo& o : capped.outlets)
      outlets.push_back({{"id", o.id},
                         {"role", o.role},
                         {"center", vec_json(o.center)},
                         {"normal", vec_json(o.normal)},
                         {"radius", o.radius},
                         {"area", o.area},
                         {"perimeter", o.perimeter}});
    report["summary"] = {
        {"n_outlets", capped.outlets.size()},
        {"n_tips_found", found.tips.size()},
        {"n_caps_of_input", n_old_caps},
        {"n_open_ends", open_ends.size()},
        {"n_cut", n_cut},
        {"n_retried", capped.retried},
        {"rejected", rejected},
        {"min_plane_surface_angle_deg", min_plane_angle},
        // Over the caps made by this run (null when it made none).
        {"min_cap_triangle_angle_deg",
         n_cut > 0 ? nlohmann::json(capped.min_rim_angle_deg) : nlohmann::json(nullptr)},
        {"min_triangle_angle_near_rims_deg",
         n_cut > 0 ? nlohmann::json(capped.min_triangle_angle_near_rims_deg)
                   : nlohmann::json(nullptr)}};
    clock.restart();
    write_surface(capped.mesh, cfg.output);
    timings["write"] = clock.seconds();
    if (handoff) {
      for (const OutletInfo& o : capped.outlets)
        if (o.role == "inlet") handoff->inlet_id = o.id;
    }
    if (!cfg.split_caps_dir.empty()) {
      ensure_directory(cfg.split_caps_dir);
      for (const OutletInfo& o : capped.outlets) {
        std::vector<char> keep(capped.mesh.triangles.size());
        for (size_t t = 0; t < keep.size(); ++t) keep[t] = capped.mesh.face_labels[t] == o.id;
        write_surface(select_triangles(capped.mesh, keep),
                      (fs::path(cfg.split_caps_dir) /
                       ((o.role == "inlet" ? std::string("inlet_") : std::string("outlet_")) +
                        std::to_string(o.id) + ".vtp"))
                          .string());
      }
    }
  }
  report["outlets"] = outlets;
  timings["total"] = total.seconds();
  report["timings_s"] = timings;
  report["warnings"] = res.warnings;
  if (!cfg.report.empty()) write_text_file(cfg.report, report.dump(2) + "\n");
  if (handoff && !cfg.tips_only) {
    handoff->surface = merge_coincident_points(std::move(res.capped.mesh));  // as read back
    handoff->frame = output_frame();
  }
  log.finish(std::to_string(outlets.size()) + " outlets");
  return report;
}

std::string volume_output_name(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::vtu:
      return "mesh.vtu";
    case VolumeFormat::msh:
      return "mesh.msh";
    case VolumeFormat::simvascular:
      return "mesh-complete";
    case VolumeFormat::openfoam:
      return "openfoam";
  }
  return "";
}

nlohmann::json run_volume(const VolumeConfig& cfg, StageHandoff* handoff) {
  check_in_out(cfg.input, cfg.output_dir, "-o");
  StageLog log("volume " + cfg.input);
  const bool handed = handoff && handoff->surface;
  const TriMesh surface = take_or_read(handoff ? &handoff->surface : nullptr, cfg.input,
                                       [](const std::string& f) { return read_surface(f); });
  const Frame frame = handed && handoff->frame ? *handoff->frame : read_surface_frame(cfg.input);
  if (!surface.has_labels())
    throw InvalidInput(cfg.input +
                       ": the surface has no CellEntityIds (run `arbormesh outlets` first)");
  VolumeResult vr;
  try {
    vr = mesh_volume(surface, cfg.params);
  } catch (const InvalidInput& e) {
    // The volume module names its input "volume input"; here it is a file.
    std::string m = e.what();
    const std::string generic = "volume input";
    if (m.rfind(generic, 0) == 0) throw InvalidInput(cfg.input + m.substr(generic.size()));
    throw;
  }
  // Separate components mesh as separate fluid regions (two trees kept by
  // --no-largest-component): meshed, and said, since a solver wants to know.
  const int32_t regions = connected_components(surface, build_topology(surface)).count;
  if (regions > 1)
    log_warning("volume " + cfg.input + ": the surface has " + std::to_string(regions) +
                " components: the mesh has " + std::to_string(regions) +
                " fluid regions that share no face");
  ensure_directory(cfg.output_dir);   // only now: a refused input leaves no empty folder
  vr.mesh.frame = frame_name(frame);  // the input's frame carries over
  const TetMesh& tets = vr.mesh;
  const MeshQuality q = mesh_quality(tets, vr.surface, &vr.face_neighbours);
  nlohmann::json out = quality_json(q);
  out["input_surface_volume"] = signed_volume(surface);
  out["fluid_regions"] = regions;
  out["frame"] = tets.frame;
  out["sizing"] = {{"uniform", cfg.params.edge_length > 0},
                   {"cells_per_radius", cfg.params.sizing.cells_per_radius},
                   {"min_edge", vr.min_edge},
                   {"max_edge", vr.max_edge},
                   {"expected_tets", vr.expected_tets},
                   {"remeshed", cfg.params.remesh && !vr.remesh_fell_back},
                   {"remesh_kept_rounds", vr.remesh_kept_rounds},
                   {"remesh_kept_triangles", vr.remesh_kept_triangles},
                   {"surface_triangles", vr.surface.num_triangles()},
                   {"min_wall_angle_deg", vr.min_wall_angle_deg}};
  // Slivers with all four corners on the surface, and the TetGen retries on the surface
  // refined around them (volume/boundary_slivers.h).
  const BoundarySliverResult& bs = vr.boundary_slivers;
  nlohmann::json remaining = nlohmann::json::array();
  for (const Vec3& c : bs.remaining) remaining.push_back(vec_json(c));
  out["boundary_slivers"] = {{"before", bs.before},
                             {"after", bs.after},
                             {"retries", bs.retries},
                             {"edges_split", bs.edges_split},
                             {"roofs_flipped", bs.roofs_flipped},
                             {"others_left", bs.others_left},
                             {"kept_retry", bs.kept_retry},
                             {"remaining", remaining}};
  out["timings_s"] = {{"sizing", vr.seconds_sizing},
                      {"remesh", vr.seconds_remesh},
                      {"tetgen", vr.seconds_tetgen},
                      {"boundary_slivers", vr.seconds_boundary_slivers}};
  const fs::path d(cfg.output_dir);
  nlohmann::json files = nlohmann::json::array();
  for (VolumeFormat f : cfg.formats) {
    const std::string path = (d / volume_output_name(f)).string();
    switch (f) {
      case VolumeFormat::vtu:
        write_vtu(tets, path);
        break;
      case VolumeFormat::msh:
        write_gmsh(tets, path, cfg.inlet_id);
        break;
      case VolumeFormat::simvascular:
        write_simvascular(tets, path, cfg.inlet_id);
        break;
      case VolumeFormat::openfoam:
        write_openfoam(tets, path, cfg.inlet_id, &vr.face_neighbours);
        break;
    }
    files.push_back(volume_output_name(f));
  }
  write_text_file((d / "mesh-quality.json").string(), out.dump(2) + "\n");
  out["files"] = files;
  out["seconds"] = log.finish(std::to_string(q.tets) + " tets, min dihedral " +
                              std::to_string(q.min_dihedral_deg) + " deg");
  return out;
}

}  // namespace arbor
