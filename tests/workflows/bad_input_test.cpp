// One test per bad input at the CLI: each case writes its input into a fresh folder, runs
// build/arbormesh (--quiet, so stderr holds only the error) and asserts the exact one-line
// message, the exit status and that no output (nor a temporary file) was left behind.
// The same table is the catalogue in docs/errors.md. "{d}" in a command or message stands
// for the case's folder.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/shapes.h"
#include "segmentation/image_io.h"
#include "surface/mesh_io.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

struct BadInput {
  std::string name;                            ///< test name
  std::function<void(const fs::path&)> setup;  ///< writes the inputs into the folder
  std::string args;                            ///< arbormesh arguments ("{d}" = the folder)
  std::string message;                         ///< the whole of stderr without the prefix
  int status;                                  ///< exit status
  int order = 0;                               ///< position in the table (docs/errors.md)
};

// Test names in ctest's listing instead of the bytes of the struct.
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

std::string with_dir(std::string s, const fs::path& d) {
  for (size_t p = s.find("{d}"); p != std::string::npos; p = s.find("{d}", p))
    s.replace(p, 3, d.string());
  return s;
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A valid small surface written by arbormesh's own writer, cut to half its size.
void truncated_surface(const fs::path& p) {
  write_surface(make_icosphere(1.0, 2), p.string());
  const std::string full = read_bytes(p);
  write_bytes(p, full.substr(0, full.size() / 2));
}

const char* kTetStl =
    "solid tet\n"
    " facet normal 0 0 0\n  outer loop\n   vertex 1 1 1\n   vertex 1 -1 -1\n   vertex -1 1 -1\n  "
    "endloop\n endfacet\n"
    " facet normal 0 0 0\n  outer loop\n   vertex 1 1 1\n   vertex -1 -1 1\n   vertex 1 -1 -1\n  "
    "endloop\n endfacet\n"
    " facet normal 0 0 0\n  outer loop\n   vertex 1 1 1\n   vertex -1 1 -1\n   vertex -1 -1 1\n  "
    "endloop\n endfacet\n"
    " facet normal 0 0 0\n  outer loop\n   vertex 1 -1 -1\n   vertex -1 -1 1\n   vertex -1 1 -1\n  "
    "endloop\n endfacet\n"
    "endsolid tet\n";

std::string ply_ascii(const std::string& vertices, const std::string& faces, int nv, int nf) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(nv) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(nf) + "\nproperty list uchar int vertex_indices\nend_header\n" + vertices +
         faces;
}

// A closed cube of 12 triangles, outward, every face labelled 1, shifted by `dx`.
TriMesh labelled_cube(double dx) {
  TriMesh m;
  for (int k = 0; k < 8; ++k) m.points.push_back(Vec3(dx + (k & 1), (k >> 1) & 1, (k >> 2) & 1));
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  m.face_labels.assign(12, 1);
  return m;
}

GrayImage small_image() {
  GrayImage img;
  img.geometry.size = {8, 8, 8};
  img.voxels.assign(512, 0.0f);
  for (int64_t k = 2; k < 6; ++k)
    for (int64_t j = 2; j < 6; ++j)
      for (int64_t i = 2; i < 6; ++i) img.at(i, j, k) = 100.0f;
  return img;
}

void image_file(const fs::path& p) { write_image(small_image(), p.string()); }

void workflow(const fs::path& d, const std::string& yaml) {
  image_file(d / "scan.nii.gz");
  write_bytes(d / "wf.yaml", yaml);
}

const std::string kGarbage = "this is not a surface file\n\x01\x02\x03 1 2 3 garbage garbage\n";

std::vector<BadInput> cases() {
  auto none = [](const fs::path&) {};
  auto file = [](const char* name, std::string bytes) {
    return [name, bytes](const fs::path& d) { write_bytes(d / name, bytes); };
  };
  auto surface = [](const char* name, TriMesh m) {
    return [name, m](const fs::path& d) { write_surface(m, (d / name).string()); };
  };
  std::vector<BadInput> v;
  // --- surfaces (arbormesh outlets) ---
  v.push_back({"SurfaceMissingFile", none, "outlets {d}/none.vtp -o {d}/out.vtp",
               "{d}/none.vtp: no such file or folder", 2});
  v.push_back({"SurfaceIsAFolder", [](const fs::path& d) { fs::create_directory(d / "dir.vtp"); },
               "outlets {d}/dir.vtp -o {d}/out.vtp", "{d}/dir.vtp: is a folder, not a surface file",
               2});
  v.push_back({"SurfaceUnsupportedExtension", file("points.xyz", "0 0 0\n"),
               "outlets {d}/points.xyz -o {d}/out.vtp",
               "{d}/points.xyz: unsupported surface extension \".xyz\" (expected .stl, .vtp, .vtk, "
               ".obj or .ply)",
               2});
  for (const char* ext : {"stl", "vtp", "vtk", "obj", "ply"}) {
    const std::string f = std::string("empty.") + ext;
    v.push_back({std::string("SurfaceEmpty") + char(std::toupper(ext[0])) + (ext + 1),
                 [f](const fs::path& d) { write_bytes(d / f, ""); },
                 "outlets {d}/" + f + " -o {d}/out.vtp",
                 "{d}/" + f + ": the file is empty (0 bytes)", 2});
  }
  v.push_back({"SurfaceGarbageStl", file("garbage.stl", kGarbage),
               "outlets {d}/garbage.stl -o {d}/out.vtp",
               "{d}/garbage.stl: not an STL file (binary bytes, and 53 bytes are shorter than a "
               "binary STL header of 84)",
               2});
  v.push_back({"SurfaceGarbageVtp", file("garbage.vtp", kGarbage),
               "outlets {d}/garbage.vtp -o {d}/out.vtp",
               "{d}/garbage.vtp: not a VTK XML PolyData (.vtp) file", 2});
  v.push_back({"SurfaceGarbageVtk", file("garbage.vtk", kGarbage),
               "outlets {d}/garbage.vtk -o {d}/out.vtp",
               "{d}/garbage.vtk: not a legacy VTK file holding POLYDATA (Unrecognized file type: "
               "this is not a surface file for file: {d}/garbage.vtk)",
               2});
  v.push_back({"SurfaceGarbageObj", file("garbage.obj", kGarbage),
               "outlets {d}/garbage.obj -o {d}/out.vtp",
               "{d}/garbage.obj: the surface is empty (no triangles)", 2});
  v.push_back({"SurfaceGarbagePly", file("garbage.ply", kGarbage),
               "outlets {d}/garbage.ply -o {d}/out.vtp",
               "{d}/garbage.ply: not a PLY file (the first line is not \"ply\")", 2});
  const std::pair<const char*, const char*> truncated[] = {
      {"stl",
       "binary STL announces 320 triangles (16084 bytes) but the file has 8042 bytes (truncated?)"},
      {"vtp",
       "cannot read the file: Cannot read cell offsets from Polys in piece 0 because the "
       "\"offsets\" array is not long enough."},
      {"vtk", "cannot read the file: Error reading binary data!"},
      {"obj", "the surface is empty (no triangles)"},  // the first half holds only "v" lines
      {"ply", "PLY data ends early or holds an unreadable value"}};
  for (const auto& [ext, msg] : truncated) {
    const std::string f = std::string("cut.") + ext;
    v.push_back({std::string("SurfaceTruncated") + char(std::toupper(ext[0])) + (ext + 1),
                 [f](const fs::path& d) { truncated_surface(d / f); },
                 "outlets {d}/" + f + " -o {d}/out.vtp", "{d}/" + f + ": " + msg, 2});
  }
  v.push_back({"SurfaceNoTriangles", file("none.stl", "solid none\nendsolid none\n"),
               "outlets {d}/none.stl -o {d}/out.vtp",
               "{d}/none.stl: the surface is empty (no triangles)", 2});
  v.push_back({"SurfaceNanCoordinatePly",
               file("nan.ply", ply_ascii("0 0 0\n1 nan 0\n0 1 0\n", "3 0 1 2\n", 3, 1)),
               "outlets {d}/nan.ply -o {d}/out.vtp",
               "{d}/nan.ply: vertex 1 has a non-finite coordinate (1.000000, nan, 0.000000)", 2});
  v.push_back({"SurfaceNanCoordinateObj", file("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n"),
               "outlets {d}/nan.obj -o {d}/out.vtp",
               "{d}/nan.obj: the surface is empty (no triangles)", 2});  // VTK drops the lines
  v.push_back({"SurfaceNanCoordinateVtk",
               file("nan.vtk",
                    "# vtk DataFile Version 3.0\nnan\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 "
                    "0 1 0 0 0 nan 0\nPOLYGONS 1 4\n3 0 1 2\n"),
               "outlets {d}/nan.vtk -o {d}/out.vtp",
               "{d}/nan.vtk: cannot read the file: Unrecognized keyword: nan", 2});
  v.push_back({"SurfaceVertexIndexOutOfRangePly",
               file("index.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 7\n", 3, 1)),
               "outlets {d}/index.ply -o {d}/out.vtp",
               "{d}/index.ply: PLY face 0 refers to vertex 7 but there are 3 vertices", 2});
  v.push_back({"SurfaceVertexIndexOutOfRangeVtk",
               file("index.vtk",
                    "# vtk DataFile Version 3.0\nidx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 "
                    "0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 9\n"),
               "outlets {d}/index.vtk -o {d}/out.vtp",
               "{d}/index.vtk: cell 0 refers to point 9 but there are 3 points", 2});
  v.push_back(
      {"SurfaceLegacyVtkNotPolydata",
       file("grid.vtk",
            "# vtk DataFile Version 3.0\ngrid\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 float\n"),
       "outlets {d}/grid.vtk -o {d}/out.vtp",
       "{d}/grid.vtk: not a legacy VTK file holding POLYDATA", 2});
  // Open surfaces are accepted when every hole is a clipped vessel end (issue 11); these two are
  // not.
  v.push_back({"SurfaceOpenHoleInAWall",
               [](const fs::path& d) {
                 TriMesh m = make_icosphere(1.0, 2);
                 m.triangles.erase(m.triangles.begin());
                 write_surface(m, (d / "holed.ply").string());
               },
               "outlets {d}/holed.ply -o {d}/out.vtp",
               "{d}/holed.ply: hole at (-0.551793, 0.80394, 0.143811) (radius 0.168193, 3 border "
               "edges): the wall along it "
               "lies in its plane (median angle 11.4471 deg < 30): a hole in the side of a wall, "
               "not a clipped vessel end",
               2});
  v.push_back({"SurfaceOpenEndsTooClose", surface("tube.ply", make_open_cylinder(1.0, 2.0, 8, 2)),
               "outlets {d}/tube.ply -o {d}/out.vtp",
               "{d}/tube.ply: the open end at (0, 0, 2) cannot be made a planar rim: its loop is "
               "too close to (shares "
               "triangles or vertices with) cut 0",
               2});
  v.push_back({"SurfaceNonManifoldEdge",
               [](const fs::path& d) {
                 TriMesh m = make_tetrahedron();
                 m.points.push_back(Vec3(2, 2, 2));
                 m.triangles.push_back({0, 1, 4});
                 write_surface(m, (d / "fin.ply").string());
               },
               "outlets {d}/fin.ply -o {d}/out.vtp",
               "{d}/fin.ply: non-manifold edge (0, 1) shared by 3 triangles, at vertex 0 at "
               "(0.57735, 0.57735, 0.57735)",
               2});
  v.push_back({"SurfaceBowTieVertex",
               [](const fs::path& d) {
                 TriMesh m = make_tetrahedron();
                 const TriMesh b = make_tetrahedron();
                 for (const Vec3& p : b.points) m.points.push_back(Vec3(2, 2, 2) - p + m.points[0]);
                 for (const Tri& f : b.triangles)
                   m.triangles.push_back({f[0] == 0 ? 0 : f[0] + 4, f[2] == 0 ? 0 : f[2] + 4,
                                          f[1] == 0 ? 0 : f[1] + 4});
                 write_surface(m, (d / "bowtie.ply").string());
               },
               "outlets {d}/bowtie.ply -o {d}/out.vtp",
               "{d}/bowtie.ply: non-manifold bow-tie vertex 0 at (0.57735, 0.57735, 0.57735): 6 "
               "triangles meet there in separate fans",
               2});
  v.push_back({"SurfaceInconsistentOrientation",
               [](const fs::path& d) {
                 TriMesh m = make_icosphere(1.0, 1);
                 std::swap(m.triangles[0][1], m.triangles[0][2]);
                 write_surface(m, (d / "flipped.ply").string());
               },
               "outlets {d}/flipped.ply -o {d}/out.vtp",
               "{d}/flipped.ply: inconsistent orientation: two triangles run edge (0, 14) the same "
               "way, at vertex 0 at (-0.525731, 0.850651, 0)",
               2});
  v.push_back({"SurfaceWithoutTips", surface("sphere.vtp", make_icosphere(1.0, 3)),
               "outlets {d}/sphere.vtp -o {d}/out.vtp",
               "find_outlets: no tips found (642 seeds, none grew into a tip; a surface without "
               "tips such as a sphere or torus?)",
               3});
  v.push_back({"SurfaceOutputWouldOverwriteInput", surface("s.vtp", make_capsule(1.0, 3.0, 12)),
               "outlets {d}/s.vtp -o {d}/s.vtp",
               "{d}/s.vtp: the output would overwrite the input (-o)", 2});
  v.push_back({"OutletsWithoutOutput", surface("s.vtp", make_capsule(1.0, 3.0, 12)),
               "outlets {d}/s.vtp",
               "outlets: -o CAPPED.vtp is required unless --tips-only is given", 2});
  v.push_back({"OutletsInletNotAPoint", surface("s.vtp", make_capsule(1.0, 3.0, 12)),
               "outlets {d}/s.vtp -o {d}/out.vtp --inlet 1,2",
               "--inlet: '1,2' is not a point X,Y,Z", 2});
  // --- volume (arbormesh volume) ---
  v.push_back({"VolumeSurfaceWithoutLabels", file("tet.stl", kTetStl),
               "volume {d}/tet.stl -o {d}/vol",
               "{d}/tet.stl: the surface has no CellEntityIds (run `arbormesh outlets` first)", 2});
  v.push_back({"VolumeUnknownFormat", surface("cube.vtp", labelled_cube(0)),
               "volume {d}/cube.vtp -o {d}/vol --formats vtu,stl",
               "formats: unknown volume format 'stl' (known: vtu, msh, simvascular, openfoam)", 2});
  v.push_back({"VolumeTetGenFailure",
               [](const fs::path& d) {
                 TriMesh a = labelled_cube(0);
                 const TriMesh b = labelled_cube(1 + 1e-9);
                 for (const Vec3& p : b.points) a.points.push_back(p);
                 for (const Tri& f : b.triangles)
                   a.triangles.push_back({f[0] + 8, f[1] + 8, f[2] + 8});
                 a.face_labels.assign(a.triangles.size(), 1);
                 write_surface(a, (d / "touching.vtp").string());
               },
               "volume {d}/touching.vtp -o {d}/vol --no-preserve-surface --no-remesh",
               "volume: TetGen failed (-pq1.4/10a2.301780e-04mO9/7o/150nz): it found a "
               "self-intersection of the surface; TetGen said: "
               "Found two duplicated facets. 1st: [3, 1, 7] #11 2nd: [3, 1, 7] #22",
               3});
  // --- images (arbormesh segment) ---
  v.push_back({"ImageMissingFile", none, "segment {d}/none.nii.gz -o {d}/m.nii.gz",
               "{d}/none.nii.gz: no such file or folder", 2});
  v.push_back({"ImageUnsupportedExtension", file("image.xyz", "not an image"),
               "segment {d}/image.xyz -o {d}/m.nii.gz",
               "read_image: {d}/image.xyz: unsupported extension \".xyz\" (use .nii, .nii.gz, "
               ".nrrd, .nhdr, .mha, .mhd, .dcm or a DICOM folder)",
               2});
  const std::tuple<const char*, const char*, const char*> images[] = {
      {"nii", "NiftiImageIO", "truncated data (1200 bytes, header and pixels need at least 2396)"},
      {"nrrd", "NrrdImageIO",
       "NRRD: hit end of header, but no \"data file\" given"},       // cut inside the header
      {"mha", "MetaImageIO", "DimSize required and not defined."}};  // cut inside the header
  for (const auto& [ext, io_class_c, cut_msg_c] : images) {
    const std::string io_class = io_class_c, cut_msg = cut_msg_c;
    const std::string cap = std::string(1, char(std::toupper(ext[0]))) + (ext + 1);
    const std::string f = std::string("empty.") + ext;
    v.push_back({"ImageEmpty" + cap, [f](const fs::path& d) { write_bytes(d / f, ""); },
                 "segment {d}/" + f + " -o {d}/m.nii.gz",
                 "read_image: {d}/" + f + ": the file is empty (0 bytes)", 2});
    const std::string g = std::string("garbage.") + ext;
    v.push_back({"ImageGarbage" + cap,
                 [g](const fs::path& d) {
                   write_bytes(d / g, "this is not an image file at all, 0123456789\n");
                 },
                 "segment {d}/" + g + " -o {d}/m.nii.gz",
                 "read_image: {d}/" + g + ": not a readable " + io_class +
                     " file (corrupt or of another format)",
                 2});
    const std::string t = std::string("cut.") + ext;
    v.push_back({"ImageTruncated" + cap,
                 [t](const fs::path& d) {
                   image_file(d / t);
                   fs::resize_file(d / t, fs::file_size(d / t) / 2);
                 },
                 "segment {d}/" + t + " -o {d}/m.nii.gz",
                 "read_image: {d}/" + t + ": cannot read: " + cut_msg, 2});
  }
  v.push_back({"SeedOutsideTheImage", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz -o {d}/m.nii.gz --seed 1e4,0,0",
               "segment: seed 0 at (10000, 0, 0) lies outside the image (voxel index (10000, 0, "
               "0), size 8x8x8)",
               2});
  v.push_back({"SeedNotAPoint", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz -o {d}/m.nii.gz --seed 1,2",
               "--seed: '1,2' is not a point X,Y,Z", 2});
  v.push_back({"ThresholdSelectsNothing", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz -o {d}/m.nii.gz --lower 500 --upper 600",
               "segment: threshold [500, 600] selects no voxel of the image range [0, 100]", 3});
  v.push_back({"LowerThresholdAboveUpper", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz -o {d}/m.nii.gz --lower 50 --upper 10",
               "segment: lower threshold 50 is above upper threshold 10", 2});
  v.push_back({"ImageOutputWouldOverwriteInput",
               [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz -o {d}/img.nii.gz",
               "{d}/img.nii.gz: the output would overwrite the input (-o)", 2});
  // --- masks (arbormesh surface) ---
  v.push_back({"EmptyMask",
               [](const fs::path& d) {
                 MaskImage z;
                 z.geometry.size = {8, 8, 8};
                 z.voxels.assign(512, 0);
                 write_mask(z, (d / "zero.nii.gz").string());
               },
               "surface {d}/zero.nii.gz -o {d}/s.vtp",
               "surface extraction: mask is empty (no voxel set)", 3});
  v.push_back({"MaskCavityKeptWithEveryComponent",
               [](const fs::path& d) {
                 MaskImage m;
                 m.geometry.size = {12, 12, 12};
                 m.voxels.assign(12 * 12 * 12, 0);
                 for (int z = 2; z < 10; ++z)
                   for (int y = 2; y < 10; ++y)
                     for (int x = 2; x < 10; ++x)
                       m.voxels[m.geometry.index(x, y, z)] =
                           !(x >= 5 && x < 7 && y >= 5 && y < 7 && z >= 5 && z < 7);
                 write_mask(m, (d / "cavity.nii.gz").string());
               },
               "surface {d}/cavity.nii.gz -o {d}/s.vtp --no-largest-component",
               "surface {d}/cavity.nii.gz: a component of the extracted surface faces inward (the "
               "surface of a cavity inside the mask: fill its holes)",
               3});
  v.push_back(
      {"UnknownSmoothingMethod", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
       "surface {d}/img.nii.gz -o {d}/s.vtp --smoothing gaussian",
       "smoothing method: \"gaussian\" is not one of volume_conserving, windowed_sinc, none", 2});
  // --- workflows (arbormesh run) ---
  v.push_back({"WorkflowMissingFile", none, "run {d}/none.yaml",
               "{d}/none.yaml: no such workflow file", 2});
  v.push_back({"WorkflowUnknownKey",
               [](const fs::path& d) {
                 workflow(d, "input: scan.nii.gz\nsurface:\n  smothing: {iterations: 5}\n");
               },
               "run {d}/wf.yaml",
               "{d}/wf.yaml:3: surface.smothing: unknown key (did you mean 'surface.smoothing'?)",
               2});
  v.push_back({"WorkflowWrongType",
               [](const fs::path& d) {
                 workflow(d, "input: scan.nii.gz\nsurface:\n  smoothing:\n    iterations: many\n");
               },
               "run {d}/wf.yaml",
               "{d}/wf.yaml:4: surface.smoothing.iterations: expected a whole number, got 'many'",
               2});
  v.push_back({"WorkflowOutOfRange",
               [](const fs::path& d) {
                 workflow(d, "input: scan.nii.gz\nsurface: {smoothing: {relaxation: 3}}\n");
               },
               "run {d}/wf.yaml",
               "{d}/wf.yaml:2: surface.smoothing.relaxation: value 3 is out of range [1e-06, 1]",
               2});
  v.push_back({"WorkflowNotOneOfTheChoices",
               [](const fs::path& d) {
                 workflow(d, "input: scan.nii.gz\nsurface: {smoothing: {method: gaussian}}\n");
               },
               "run {d}/wf.yaml",
               "{d}/wf.yaml:2: surface.smoothing.method: 'gaussian' is not one of "
               "volume_conserving, windowed_sinc, none",
               2});
  v.push_back({"WorkflowMissingInput", [](const fs::path& d) { workflow(d, "output_dir: out\n"); },
               "run {d}/wf.yaml",
               "{d}/wf.yaml: input: missing: give input (an image), segmentation.input (a mask) or "
               "surface.input (a surface)",
               2});
  v.push_back({"WorkflowInputNotFound",
               [](const fs::path& d) { workflow(d, "input: nothere.nii.gz\n"); }, "run {d}/wf.yaml",
               "{d}/wf.yaml:1: input: {d}/nothere.nii.gz: no such file or folder", 2});
  v.push_back({"WorkflowNotValidYaml", [](const fs::path& d) { workflow(d, "input: [1, 2\n"); },
               "run {d}/wf.yaml", "{d}/wf.yaml:2: not valid YAML: end of sequence flow not found",
               2});
  v.push_back({"WorkflowNotAMapping", [](const fs::path& d) { workflow(d, "- a\n- b\n"); },
               "run {d}/wf.yaml",
               "{d}/wf.yaml:1: the workflow must be a mapping of keys (input:, output_dir:, …)",
               2});
  v.push_back({"WorkflowSetUnknownKey",
               [](const fs::path& d) { workflow(d, "input: scan.nii.gz\n"); },
               "run {d}/wf.yaml --set surface.smoothing.iteration=7",
               "--set: surface.smoothing.iteration: unknown key (did you mean "
               "'surface.smoothing.iterations'?)",
               2});
  v.push_back({"WorkflowSetNotKeyValue",
               [](const fs::path& d) { workflow(d, "input: scan.nii.gz\n"); },
               "run {d}/wf.yaml --set iterations", "--set: 'iterations' is not key.path=value", 2});
  // --- command line ---
  v.push_back({"UnknownOption", none, "segment {d}/a.nii.gz -o {d}/m.nii.gz --bogus",
               "The following argument was not expected: --bogus (see arbormesh --help)", 2});
  v.push_back({"UnknownCommand", none, "frobnicate",
               "unknown command 'frobnicate' (see arbormesh --help)", 2});
  v.push_back({"NoCommand", none, "", "A subcommand is required (see arbormesh --help)", 2});
  v.push_back({"MissingRequiredOutput", [](const fs::path& d) { image_file(d / "img.nii.gz"); },
               "segment {d}/img.nii.gz", "--output is required (see arbormesh --help)", 2});
  v.push_back({"PhantomWithNothingToWrite", none, "phantom",
               "phantom: nothing to write (give -o, --truth, --surface or --dicom)", 2});
  for (size_t i = 0; i < v.size(); ++i) v[i].order = static_cast<int>(i);
  return v;
}

// Every regular file under `d` (relative paths, sorted).
std::vector<std::string> files_under(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(d))
    if (!e.is_directory()) v.push_back(fs::relative(e.path(), d).string());
  std::sort(v.begin(), v.end());
  return v;
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, OneLineErrorAndExitStatus) {
  const BadInput& c = GetParam();
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "bad_input" / c.name;
  fs::remove_all(d);
  fs::create_directories(d);
  c.setup(d);
  const std::vector<std::string> before = files_under(d);

  const fs::path errf = d.parent_path() / (c.name + ".stderr");
  const std::string cmd = std::string(ARBORMESH_EXE) + " --quiet " + with_dir(c.args, d) + " 2> " +
                          errf.string() + " > /dev/null";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc)) << "arbormesh did not exit normally (signal?) for: " << cmd;
  const std::string err = read_bytes(errf);
  EXPECT_EQ(WEXITSTATUS(rc), c.status) << err;
  // Exactly one line, "arbormesh: error: <where>: <what>".
  ASSERT_FALSE(err.empty());
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(err.rfind("arbormesh: error: ", 0), 0u) << err;
  EXPECT_EQ(err, "arbormesh: error: " + with_dir(c.message, d) + "\n");
  // No output and no temporary file: the folder holds exactly the files the case wrote.
  // (arbormesh volume creates its output folder only once the mesh is made.)
  EXPECT_EQ(files_under(d), before);

  // ARBOR_ERRORS_MD_DIR=folder: one docs/errors.md table row per case (see that file).
  if (const char* md = std::getenv("ARBOR_ERRORS_MD_DIR")) {
    std::string input;
    for (char ch : c.name)
      input += std::isupper(static_cast<unsigned char>(ch)) && !input.empty()
                   ? std::string(" ") + char(std::tolower(ch))
                   : std::string(1, char(std::tolower(ch)));
    const std::string folder = d.string() + "/";
    auto plain = [&](std::string s) {
      for (size_t p = s.find(folder); p != std::string::npos; p = s.find(folder, p))
        s.erase(p, folder.size());
      for (size_t p = s.find('|'); p != std::string::npos; p = s.find('|', p + 2))
        s.replace(p, 1, "\\|");
      return s;
    };
    char num[16];
    std::snprintf(num, sizeof num, "%03d", c.order);
    std::ofstream(fs::path(md) / (std::string(num) + ".md"))
        << "| " << input << " | `arbormesh " << plain(with_dir(c.args, d)) << "` | `` "
        << plain(err.substr(0, err.size() - 1)) << " `` | " << WEXITSTATUS(rc) << " |\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Cli, BadInputTest, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<BadInput>& i) { return i.param.name; });

}  // namespace
