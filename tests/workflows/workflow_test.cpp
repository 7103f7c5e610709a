// The YAML workflow runner end to end on phantoms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/errors.h"
#include "core/mesh_check.h"
#include "outlets/outlet_stage.h"
#include "phantoms/phantom.h"
#include "segmentation/image_io.h"
#include "surface/mesh_io.h"
#include "volume/mesh_volume.h"
#include "volume/quality.h"
#include "workflows/config.h"
#include "workflows/phantom_families.h"
#include "workflows/runner.h"

namespace fs = std::filesystem;
using namespace arbor;
using nlohmann::json;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "workflow" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The small noisy grayscale Y phantom of these tests.
PhantomParams y_phantom_params() {
  PhantomParams p;
  p.generations = 1;
  p.seed = 7;
  return p;
}

// The Y phantom written to `image`, and its truth.
PhantomTree write_phantom(const fs::path& image) {
  const PhantomParams p = y_phantom_params();
  const PhantomTree tree = make_phantom_tree(p);
  write_image(rasterize_gray(tree, phantom_geometry(tree, p.spacing), p), image.string());
  return tree;
}

json load(const fs::path& yaml, const std::string& text,
          const std::vector<std::string>& sets = {}) {
  std::ofstream(yaml) << text;
  return load_workflow(yaml.string(), sets);
}

}  // namespace

TEST(Workflow, NoisyImageToLabelledVolumeMesh) {
  const fs::path d = fresh("e2e");
  const PhantomTree tree = write_phantom(d / "scan.nii.gz");
  const json cfg = load(d / "case.yaml",
                        "input: scan.nii.gz\n"
                        "output_dir: out\n"
                        "segmentation: {lower: 200}\n"
                        "surface: {smoothing: {iterations: 10}}\n"
                        "volume: {edge_length: 0.5}\n");
  EXPECT_EQ(cfg["output_dir"], (d / "out").string());
  const json rep = run_workflow(cfg);
  EXPECT_EQ(rep["status"], "done");
  for (const char* f :
       {"mask.nii.gz", "surface.vtp", "capped.vtp", "outlets.json", "mesh.vtu", "mesh.msh",
        "mesh-complete/mesh-complete.mesh.vtu", "mesh-quality.json", "report.json"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // One outlet per phantom tip, each at a true tip: centre within 1.5 r of the tip's axis
  // segment between its base and its end, normal within 30° of its axis.
  std::ifstream oin(d / "out" / "outlets.json");
  const json outlets = json::parse(oin);
  ASSERT_EQ(outlets["outlets"].size(), tree.tips.size());
  std::vector<int> matched(tree.tips.size(), 0);
  for (const auto& o : outlets["outlets"]) {
    const Eigen::Vector3d c(o["center"][0], o["center"][1], o["center"][2]);
    const Eigen::Vector3d n(o["normal"][0], o["normal"][1], o["normal"][2]);
    for (size_t k = 0; k < tree.tips.size(); ++k) {
      const PhantomTip& t = tree.tips[k];
      const double along = (c - t.base).dot(t.axis), len = (t.end - t.base).dot(t.axis);
      const double off = ((c - t.base) - along * t.axis).norm();
      if (along > 0 && along < len && off < 0.5 * t.radius &&
          n.dot(t.axis) > std::cos(30.0 * M_PI / 180))
        ++matched[k];
    }
  }
  for (size_t k = 0; k < tree.tips.size(); ++k) EXPECT_EQ(matched[k], 1) << "tip " << k;
  // The volume mesh: every boundary id present, volume equal to the capped surface's.
  std::ifstream qin(d / "out" / "mesh-quality.json");
  const json q = json::parse(qin);
  EXPECT_EQ(q["surfaces"].size(), tree.tips.size() + 1);
  EXPECT_LT(std::abs(q["volume_relative_difference"].get<double>()), 1e-6);
  EXPECT_GT(q["min_dihedral_deg"].get<double>(), 1.0);
  // A coarse interior (0.5 mm) against the finer kept surface: held at the 99th percentile.
  EXPECT_LT(q["radius_edge"]["p99"].get<double>(), 2.0);
  for (const char* s : {"segmentation", "surface", "outlets", "volume"}) {
    ASSERT_TRUE(rep["stages"].contains(s)) << s;
    EXPECT_GT(rep["stages"][s]["seconds"].get<double>(), 0.0) << s;
    EXPECT_GT(rep["stages"][s]["peak_rss_bytes"].get<int64_t>(), 0) << s;
  }
  // The surface encloses the phantom's volume.
  const TriMesh m = read_surface((d / "out" / "surface.vtp").string());
  const MeshReport r = check_mesh(m, "surface");
  EXPECT_TRUE(r.closed && r.outward);
  // The blur of the CT-like image moves the half-maximum contour of a tube of radius R
  // inwards by about σ²/(2R) (σ = 0.3 mm, R ≈ 1.6 mm: −3.5 % of the volume); the surface
  // is held to 5 % of the analytic volume.
  const double truth = phantom_volume(tree, 0.05);
  EXPECT_NEAR(r.volume / truth, 1.0, 0.05);
  std::ifstream in(d / "out" / "report.json");
  const json saved = json::parse(in);
  EXPECT_EQ(saved["config"]["segmentation"]["lower"], 200.0);
  EXPECT_EQ(saved["arbormesh_version"].get<std::string>().empty(), false);
}

TEST(Workflow, UnchangedStagesAreSkippedAndForceReruns) {
  const fs::path d = fresh("rerun");
  write_phantom(d / "scan.nii.gz");
  const std::string text =
      "input: scan.nii.gz\nsegmentation: {lower: 200}\nsurface: {smoothing: {iterations: "
      "2}}\noutlets: {enabled: false}\n";
  const json cfg = load(d / "w.yaml", text);
  run_workflow(cfg);
  const auto t0 = fs::last_write_time(d / "w-out" / "surface.vtp");
  const json again = run_workflow(cfg);
  EXPECT_TRUE(again["stages"]["segmentation"]["skipped"].get<bool>());
  EXPECT_TRUE(again["stages"]["surface"]["skipped"].get<bool>());
  EXPECT_EQ(fs::last_write_time(d / "w-out" / "surface.vtp"), t0);
  // A changed setting re-runs only the stages from there on.
  const json changed = run_workflow(load(d / "w.yaml", text, {"surface.smoothing.iterations=3"}));
  EXPECT_TRUE(changed["stages"]["segmentation"]["skipped"].get<bool>());
  EXPECT_FALSE(changed["stages"]["surface"]["skipped"].get<bool>());
  RunOptions force;
  force.force = true;
  const json forced = run_workflow(cfg, force);
  EXPECT_FALSE(forced["stages"]["segmentation"]["skipped"].get<bool>());
}

namespace {
std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

// Within a run each stage hands its result on in memory; what it hands on is what reading
// the checkpoint would give. A stage whose predecessor was skipped reads the file: its
// outputs must be the same bytes as those of the run that handed everything on.
TEST(Workflow, HandedOnInMemoryEqualsReadFromFile) {
  const fs::path d = fresh("handoff");
  // MetaImage keeps the geometry in full precision, the mask's NIfTI in float32: a spacing
  // of 0.3 mm changes on the way through the checkpoint.
  const PhantomParams p = y_phantom_params();
  const PhantomTree tree = make_phantom_tree(p);
  const Eigen::Vector3d spacing(0.3, 0.3, 0.3);
  write_image(rasterize_gray(tree, phantom_geometry(tree, spacing), p), (d / "scan.mha").string());
  ASSERT_NE(static_cast<double>(static_cast<float>(0.3)), 0.3);
  const std::string text =
      "input: scan.mha\nsegmentation: {lower: 200}\nsurface: {smoothing: {iterations: "
      "5}}\nvolume: {edge_length: 0.6, formats: [vtu, msh]}\n";
  const json cfg = load(d / "w.yaml", text);
  const fs::path out = d / "w-out";
  run_workflow(cfg);
  std::map<std::string, std::string> handed;
  for (const char* f : {"surface.vtp", "capped.vtp", "mesh.vtu", "mesh.msh"}) {
    handed[f] = file_bytes(out / f);
    ASSERT_GT(handed[f].size(), 1000u) << f;
  }
  // Each output removed in turn: its stage runs again from the file before it (the stages
  // before it are skipped), the stages after it are skipped (their input is unchanged).
  const std::vector<std::pair<std::string, std::string>> reruns = {
      {"surface.vtp", "surface"}, {"capped.vtp", "outlets"}, {"mesh.vtu", "volume"}};
  for (const auto& [file, stage] : reruns) {
    fs::remove(out / file);
    const json rep = run_workflow(cfg);
    for (const char* s : {"segmentation", "surface", "outlets", "volume"})
      EXPECT_EQ(rep["stages"][s]["skipped"].get<bool>(), s != stage) << file << ": " << s;
    for (const auto& [f, bytes] : handed)
      EXPECT_TRUE(file_bytes(out / f) == bytes) << f << " differs after re-running " << stage;
  }
}

TEST(Workflow, FailingStageIsNamedAndEarlierOutputsKept) {
  const fs::path d = fresh("fail");
  write_phantom(d / "scan.nii.gz");
  // A threshold above every voxel selects nothing: the segmentation stage fails.
  const json cfg = load(d / "w.yaml", "input: scan.nii.gz\nsegmentation: {lower: 1e6}\n");
  try {
    run_workflow(cfg);
    FAIL() << "no error";
  } catch (const StageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("stage segmentation: ", 0), 0u) << e.what();
  }
  std::ifstream in(d / "w-out" / "report.json");
  const json rep = json::parse(in);
  EXPECT_EQ(rep["status"], "failed");
  EXPECT_EQ(rep["failed_stage"], "segmentation");
  EXPECT_FALSE(fs::exists(d / "w-out" / "mask.nii.gz"));
  // Only the report: no partial or temporary file.
  int n = 0;
  for (auto& e : fs::directory_iterator(d / "w-out")) ++n, (void)e;
  EXPECT_EQ(n, 1);
}

TEST(Workflow, StartsFromASurfaceFile) {
  const fs::path d = fresh("from-surface");
  const PhantomTree tree = write_phantom(d / "scan.nii.gz");
  // Make a surface through the runner once, then start a second workflow from it.
  run_workflow(load(d / "a.yaml",
                    "input: scan.nii.gz\nsegmentation: {lower: 200}\noutlets: {enabled: false}\n"));
  fs::copy(d / "a-out" / "surface.vtp", d / "model.vtp");
  const json rep =
      run_workflow(load(d / "b.yaml", "surface: {input: model.vtp}\nvolume: {enabled: false}\n"));
  EXPECT_FALSE(rep["stages"].contains("segmentation"));
  EXPECT_FALSE(rep["stages"].contains("surface"));
  EXPECT_EQ(rep["status"], "done");
  EXPECT_EQ(rep["stages"]["outlets"]["outlets"].get<size_t>(), tree.tips.size());
  const TriMesh capped = read_surface((d / "b-out" / "capped.vtp").string());
  EXPECT_TRUE(check_mesh(capped, "capped").closed);
  EXPECT_EQ(*std::max_element(capped.face_labels.begin(), capped.face_labels.end()),
            static_cast<int32_t>(tree.tips.size()) + 1);
  EXPECT_FALSE(fs::exists(d / "b-out" / "mesh.vtu"));
}

namespace {

// A family's tree (workflows/phantom_families.h) from its surface through `run` to the
// volume mesh with the defaults: the run's report and mesh-quality.json.
void run_family_tree(PhantomFamily f, uint32_t seed, json* rep, json* quality) {
  const std::string name = phantom_family_name(f) + std::to_string(seed);
  const fs::path d = fresh(name);
  const PhantomParams p = family_params(f, seed);
  write_surface(family_surface(f, make_phantom_tree(p), p), (d / "tree.vtp").string());
  *rep = run_workflow(load(d / "c.yaml", "surface: {input: tree.vtp}\nvolume: {formats: [vtu]}\n"));
  ASSERT_EQ((*rep)["status"], "done") << rep->dump();
  std::ifstream in(d / "c-out" / "mesh-quality.json");
  *quality = json::parse(in);
}

}  // namespace

// A decimated tree (the coarse family: a 2 mm trunk whose wall triangles run several
// radii along it) from its surface to the volume mesh with the defaults. The wall remesh
// folded over itself on its trunk (19 crossing pairs), so the volume stage meshed the
// decimated wall as given: min dihedral 0.12 deg, 875 tets below 10 deg, 2,132 faces
// over 70 deg non-orthogonality, 387 s. Now the remesh is used, and in about 10 s the mesh
// meets checkMesh's bounds (by hand: "Mesh OK", one face over 70 deg as a warning; the
// skewness below is checkMesh's formula, Quality.BoundaryFaceSkewnessIsOpenFoams).
// Measured: 0 tets below 10 deg and no face over 70 deg with the caps sized by the
// vessel's radius; 9 tets at 8.1-9.5 deg (each on a 0.06 mm wall edge of the trunk) and
// one face at 73.8 deg since the caps' vertices are sized by their own edges: the
// remeshed trunk moves with any change of the sizing (gradation 0.2499 / 0.2501 / 0.26:
// 0 / 1 / 6 tets below 10 deg). Since the needles of the decimated wall are split before
// the cuts (RefineCoarseParams::needle_length): 0 tets below 10 deg, no face over 70 deg,
// skewness 0.92.
TEST(Workflow, CoarseDecimatedTreeMeshesToSolverQuality) {
  json rep, q;
  run_family_tree(PhantomFamily::coarse, 1, &rep, &q);
  EXPECT_GE(rep["stages"]["outlets"]["outlets"].get<size_t>(), 55u);  // 62 of 64 ends
  EXPECT_TRUE(q["sizing"]["remeshed"].get<bool>());
  EXPECT_LE(q["tets_below_10_deg"].get<long long>(), 20);
  EXPECT_GE(q["min_dihedral_deg"].get<double>(), 5.0);
  EXPECT_LE(q["openfoam"]["severely_non_orthogonal_faces"].get<long long>(), 5);
  EXPECT_LT(q["openfoam"]["max_non_orthogonality_deg"].get<double>(), 80.0);
  EXPECT_LT(q["openfoam"]["max_skewness"].get<double>(), 4.0);  // checkMesh fails above 4
}

// The extremely coarse tree of seed 6: the wall remesh crossed itself where two walls of a
// thin ridge nearly touch (6 pairs of triangles), so the volume stage meshed the whole
// decimated wall as given: min dihedral 0.37 deg, 482 tets below 10 deg, 2,541 faces over
// 70 deg, 287 s. Now the remesh is done again with the given wall kept around the crossing
// (one round, 27 input triangles kept): measured 3 tets below 10 deg (all corners on the kept
// ridge), 23 faces over 70 deg, skewness 2.6, 18 s. Which trees cross when remeshed changes
// with every change to the outlets found and cut: with the retry a radius out
// (CappingParams::retry_far_shift) none of seeds 1-14 crossed, and the test capped seed 6
// without it; with the decimated ends' rules seed 6 crossed with the defaults; since the
// mean axis (OutletParams::axis_ball_radii) it crosses neither way. Seed 15 crosses with the
// defaults: 9 pairs near (9.1, -22.5, -34.0), 27 triangles kept, then 3 tets below 10 deg, 17
// faces over 70 deg, skewness 1.9 (through the CLI). With the planes moved down from the
// ends where their axis is unclear (OutletParams::apex_clearance_radii) it no longer crosses,
// so the test caps it without that, as the finder was when this case was measured. The
// finder-independent case is MeshVolume.RemeshThatCrossesNearACornerKeepsTheGivenWallThere
// (two boxes nearly touching).
TEST(Workflow, RemeshThatCrossesKeepsTheGivenWallOnlyThere) {
  const PhantomParams pp = family_params(PhantomFamily::coarse_extreme, 15);
  const TriMesh tree = family_surface(PhantomFamily::coarse_extreme, make_phantom_tree(pp), pp);
  OutletStageParams sp;
  sp.find.apex_clearance_radii = 0;
  const OutletStageResult capped = find_and_cap_outlets(tree, sp, "coarse_extreme15");
  const VolumeResult v = mesh_volume(capped.capped.mesh);
  EXPECT_FALSE(v.remesh_fell_back);
  EXPECT_GE(v.remesh_kept_rounds, 1);
  EXPECT_GT(v.remesh_kept_triangles, 0);
  const MeshQuality q = mesh_quality(v.mesh, v.surface, &v.face_neighbours);
  EXPECT_LE(q.tets_below_10_deg, 20);
  EXPECT_LE(q.faces_non_orthogonal_over_70, 100);
  EXPECT_LT(q.max_skewness, 4.0);
}

TEST(Workflow, DicomSeriesFolderToLabelledVolumeMesh) {
  const fs::path d = fresh("dicom");
  const PhantomParams p = y_phantom_params();
  const PhantomTree tree = make_phantom_tree(p);
  write_dicom_series(rasterize_gray(tree, phantom_geometry(tree, p.spacing), p),
                     (d / "series").string());
  const json rep = run_workflow(load(d / "w.yaml",
                                     "input: series\n"
                                     "segmentation: {lower: 200}\n"
                                     "volume: {edge_length: 0.5, formats: [vtu]}\n"));
  EXPECT_EQ(rep["status"], "done");
  EXPECT_EQ(rep["stages"]["outlets"]["outlets"].get<size_t>(), tree.tips.size());
  std::ifstream qin(d / "w-out" / "mesh-quality.json");
  const json q = json::parse(qin);
  EXPECT_EQ(q["surfaces"].size(), tree.tips.size() + 1);
  EXPECT_GT(q["tets"].get<int64_t>(), 1000);
  EXPECT_TRUE(fs::exists(d / "w-out" / "mesh.vtu"));
  EXPECT_FALSE(fs::exists(d / "w-out" / "mesh.msh"));
}

// The real CT level set of an abdominal aorta (vmtk test data): one inlet and two outlets.
TEST(Workflow, RealAortaLevelSetGivesInletAndTwoOutlets) {
  const fs::path data = fs::path(ARBOR_DATA_DIR) / "vmtk-aorta" / "aorta-final-levelset.mha";
  if (!fs::exists(data))
    GTEST_SKIP() << "no real data at " << data << " (../shared/data is absent)";
  const fs::path d = fresh("aorta");
  const json rep =
      run_workflow(load(d / "aorta.yaml", "input: " + data.string() +
                                              "\n"
                                              "segmentation: {upper: -1.0e-6}\n"
                                              "volume: {edge_length: 1.0, formats: [msh]}\n"));
  EXPECT_EQ(rep["stages"]["segmentation"]["voxels"], 11590);
  std::ifstream oin(d / "aorta-out" / "outlets.json");
  const json o = json::parse(oin);
  ASSERT_EQ(o["outlets"].size(), 3u);
  EXPECT_EQ(o["outlets"][0]["id"], 2);
  EXPECT_EQ(o["outlets"][0]["role"], "inlet");  // the largest: the aorta itself
  EXPECT_EQ(o["outlets"][2]["id"], 4);
  // Ground truth (the openings of aorta-surface-open-ends.stl, in the surface's frame where
  // x and y are negated relative to the image's physical frame): each cut lies within
  // two radii of an opening, a little inside the vessel, with its normal within 25°.
  const double truth[3][6] = {{220.98, 177.78, 20.9941, -0.1441, 0.9881, -0.0539},
                              {235.168, 101.551, 28.9689, -0.0424, -0.9902, 0.1328},
                              {210.103, 102.861, 30.7382, -0.0424, -0.9902, 0.1328}};
  for (const auto& t : truth) {
    const Eigen::Vector3d c(-t[0], -t[1], t[2]), n(-t[3], -t[4], t[5]);
    bool found = false;
    for (const auto& out : o["outlets"]) {
      const Eigen::Vector3d oc(out["center"][0], out["center"][1], out["center"][2]);
      const Eigen::Vector3d on(out["normal"][0], out["normal"][1], out["normal"][2]);
      const double r = out["radius"];
      found = found || ((oc - c).norm() < 2.0 * r && on.dot(n) > std::cos(25.0 * M_PI / 180));
    }
    EXPECT_TRUE(found) << "no outlet at the opening (" << c.transpose() << ")";
  }
  std::ifstream min(d / "aorta-out" / "mesh.msh");
  const std::string msh((std::istreambuf_iterator<char>(min)), std::istreambuf_iterator<char>());
  for (const char* name : {"\"wall\"", "\"inlet\"", "\"outlet_3\"", "\"outlet_4\"", "\"fluid\""})
    EXPECT_NE(msh.find(name), std::string::npos) << name;
}

namespace {

fs::path real_ct() { return fs::path(ARBOR_DATA_DIR) / "vmtk-aorta" / "aorta.mha"; }

// The real CT thresholded to its whole visible arterial tree, run in `d` (outputs in
// d/ct-out) with the given `volume:` settings.
json run_real_ct(const fs::path& d, const std::string& volume) {
  return run_workflow(
      load(d / "ct.yaml",
           "input: " + real_ct().string() +
               "\n"
               "segmentation: {lower: 1100, upper: 4000, seeds: [[-218.85, -174.03, 18.0]]}\n"
               "volume: " +
               volume + "\n"));
}

}  // namespace

// The real CT itself, thresholded to the whole visible arterial tree (renal and iliac
// branches): the smoothed surface has vessels that nearly touch, where plain smoothing made
// it cross itself and TetGen refused it. Every stage now completes.
TEST(Workflow, RealAortaCtWholeArterialTreeMeshes) {
  if (!fs::exists(real_ct()))
    GTEST_SKIP() << "no real data at " << real_ct() << " (../shared/data is absent)";
  const fs::path d = fresh("aorta-ct");
  const json rep = run_real_ct(d, "{edge_length: 1.5, formats: [msh]}");
  EXPECT_EQ(rep["status"], "done");
  const json& surf = rep["stages"]["surface"];
  EXPECT_TRUE(surf["crossing_free"].get<bool>());
  EXPECT_GT(surf["crossings_after_smoothing"].get<int64_t>(), 0);  // the case this guards
  EXPECT_GT(surf["vertices_restored"].get<int>(), 0);
  EXPECT_LT(surf["vertices_restored"].get<int>(), 1000);
  const double v0 = surf["volume_before_smoothing_mm3"], v1 = surf["volume_mm3"];
  EXPECT_NEAR(v1, v0, 1e-4 * v0);
  std::ifstream oin(d / "ct-out" / "outlets.json");
  const json o = json::parse(oin);
  EXPECT_GE(o["outlets"].size(), 8u);
  EXPECT_TRUE(o["summary"]["rejected"].empty()) << o["summary"]["rejected"].dump();
  EXPECT_GT(rep["stages"]["volume"]["tets"].get<int64_t>(), 10000);
}

// The same CT with the defaults: the mesh is sized from the local radius. The aorta's
// own ends are not capped (it runs out of the segmented region), so its radius (about
// 10 mm) must come from the rays across it, not from the largest cap (about 2.1 mm):
// sized by the caps, the mesh had 3.6 M tets; by the aorta, under a million.
TEST(Workflow, RealAortaCtWithDefaultsSizesTheAortaByItsRadius) {
  if (!fs::exists(real_ct()))
    GTEST_SKIP() << "no real data at " << real_ct() << " (../shared/data is absent)";
  const fs::path d = fresh("aorta-ct-defaults");
  const json rep = run_real_ct(d, "{formats: [msh]}");
  ASSERT_EQ(rep["status"], "done");
  // A rounded vessel end about 1.5 radii past a bend: its growth ends on a disc whose
  // normals give rho 0.62-0.71 (0.59 with the serial smoothing), so rho_max 0.6 lost it.
  std::ifstream oin(d / "ct-out" / "outlets.json");
  const json o = json::parse(oin);
  double nearest = 1e300;
  for (const auto& x : o["outlets"])
    nearest = std::min(nearest, std::hypot(x["center"][0].get<double>() + 215.6,
                                           x["center"][1].get<double>() + 297.6,
                                           x["center"][2].get<double>() - 19.1));
  EXPECT_LT(nearest, 1.5) << "no outlet at the end past the bend (-215.6, -297.6, 19.1)";
  const json& vol = rep["stages"]["volume"];
  double largest_cap = 0;
  for (const auto& f : vol["surfaces"])
    if (f["id"].get<int>() >= 2) largest_cap = std::max(largest_cap, f["area"].get<double>());
  EXPECT_LT(std::sqrt(largest_cap / M_PI), 3.0);  // 2.62 mm: a face on the image border, opened
  EXPECT_GT(vol["sizing"]["max_edge"].get<double>(), 8.0 / 4);  // aorta r ≥ 8 mm, h = r / 4
  EXPECT_LT(vol["tets"].get<int64_t>(), 1000000);
  EXPECT_GT(vol["tets"].get<int64_t>(), 100000);
  EXPECT_GE(vol["min_dihedral_deg"].get<double>(), 10.0);
}
