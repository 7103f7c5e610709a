// Output coordinate frame: LPS by default, RAS on request, said in report.json and in
// the VTK files' field data.
#include "surface/frame.h"

#include <gtest/gtest.h>
#include <vtkFieldData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/log.h"
#include "phantoms/phantom.h"
#include "segmentation/image_io.h"
#include "surface/mesh_io.h"
#include "workflows/config.h"
#include "workflows/runner.h"

namespace arbor {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string vtu_frame(const fs::path& p) {
  auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  r->SetFileName(p.string().c_str());
  r->Update();
  auto* a = vtkStringArray::SafeDownCast(r->GetOutput()->GetFieldData()->GetAbstractArray("Frame"));
  return a && a->GetNumberOfValues() == 1 ? a->GetValue(0) : std::string("(none)");
}

json run_in(const fs::path& d, const std::string& frame) {
  std::ofstream(d / (frame + ".yaml")) << "input: scan.nii.gz\noutput_dir: " << frame
                                       << "\nsegmentation: {lower: 200}\nsurface: {frame: " << frame
                                       << "}\nvolume: {formats: [vtu, simvascular]}\n";
  return run_workflow(load_workflow((d / (frame + ".yaml")).string()));
}

TEST(Frame, LpsByDefaultRasNegatesXAndY) {
  set_verbosity(Verbosity::quiet);
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "volume" / "frame";
  fs::remove_all(d);
  fs::create_directories(d);
  PhantomParams p;
  p.generations = 1;
  p.seed = 7;
  const PhantomTree tree = make_phantom_tree(p);
  write_image(rasterize_gray(tree, phantom_geometry(tree, p.spacing), p),
              (d / "scan.nii.gz").string());
  const json lps = run_in(d, "lps"), ras = run_in(d, "ras");
  EXPECT_EQ(lps["frame"], "LPS");
  EXPECT_EQ(ras["frame"], "RAS");
  for (const char* f : {"lps", "ras"}) {
    const std::string want = std::string(f) == "lps" ? "LPS" : "RAS";
    const json q = json::parse(std::ifstream(d / f / "mesh-quality.json"));
    EXPECT_EQ(q["frame"], want);
    EXPECT_EQ(vtu_frame(d / f / "mesh.vtu"), want) << f;
    EXPECT_EQ(vtu_frame(d / f / "mesh-complete" / "mesh-complete.mesh.vtu"), want) << f;
    EXPECT_EQ(frame_name(read_surface_frame((d / f / "surface.vtp").string())), want) << f;
    EXPECT_EQ(frame_name(read_surface_frame((d / f / "capped.vtp").string())), want) << f;
  }
  // The surface in RAS is the LPS one with x and y negated, exactly.
  const TriMesh a = read_surface((d / "lps" / "surface.vtp").string());
  const TriMesh b = read_surface((d / "ras" / "surface.vtp").string());
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  const BoundingBox ba = bounding_box(a), bb = bounding_box(b);
  EXPECT_EQ(bb.min.x(), -ba.max.x());
  EXPECT_EQ(bb.max.y(), -ba.min.y());
  EXPECT_EQ(bb.min.z(), ba.min.z());
  EXPECT_EQ(bb.max.z(), ba.max.z());
  // Outlets: same count, centres mirrored (the outlet stage's sums round differently in
  // the turned frame: measured differences up to 1e-5 mm; bound 1e-3 mm, voxel 0.25 mm).
  const json oa = json::parse(std::ifstream(d / "lps" / "outlets.json"));
  const json ob = json::parse(std::ifstream(d / "ras" / "outlets.json"));
  ASSERT_EQ(oa["outlets"].size(), ob["outlets"].size());
  for (size_t i = 0; i < oa["outlets"].size(); ++i) {
    const json& x = oa["outlets"][i];
    const json& y = ob["outlets"][i];
    EXPECT_NEAR(y["center"][0].get<double>(), -x["center"][0].get<double>(), 1e-3);
    EXPECT_NEAR(y["center"][1].get<double>(), -x["center"][1].get<double>(), 1e-3);
    EXPECT_NEAR(y["center"][2].get<double>(), x["center"][2].get<double>(), 1e-3);
  }
}

TEST(FrameBadInput, UnknownFrame) {
  EXPECT_THROW(parse_frame("xyz"), InvalidInput);
  EXPECT_EQ(parse_frame("RAS"), Frame::ras);
  EXPECT_THROW(load_workflow_text("input: x\nsurface: {frame: rsa}\n", "/tmp", "w.yaml"),
               InvalidInput);
}

}  // namespace
}  // namespace arbor
