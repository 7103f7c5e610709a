// Every input a fuzzer found (tests/fuzz/regressions/<target>/<name>) is fed through the
// code path of its target (tests/fuzz/*_fuzz.cpp) and must give the clean one-line error
// listed here. Before the fixes each crashed, hung, ran out of memory or broke the
// one-line rule (see the comment of each case).
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/mesh_check.h"
#include "segmentation/image_io.h"
#include "surface/mesh_io.h"
#include "workflows/config.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

struct Regression {
  std::string target;   ///< fuzz target (folder under tests/fuzz/regressions/)
  std::string file;     ///< saved input
  std::string message;  ///< the whole error message; "{p}" = the path read
  std::string why;      ///< what happened before the fix
  std::string
      alt;  ///< another accepted message ("" = none): where the outcome depends on the build
};

void PrintTo(const Regression& r, std::ostream* os) { *os << r.target << "/" << r.file; }

std::vector<Regression> regressions() {
  return {
      {"fuzz_ply", "header-line-with-control-bytes.ply",
       "{p}: PLY header line \"element face H???``??ty list uchar int vertex_indices\" is "
       "malformed",
       "the header line, with a CR, NULs and a byte 0xAB in it, was quoted as it was: a message of "
       "two lines"},
      {"fuzz_stl", "solid-then-binary-bytes-huge-count.stl",
       "{p}: binary STL announces 471604252 triangles (23580212684 bytes) but the file has 146 "
       "bytes (truncated?)",
       "starts with \"solid\" but VTK reads it as binary: it allocated 471 M triangles (timeout, "
       "17 GB)"},
      {"fuzz_vtp", "lines-announced-but-absent.vtp",
       "{p}: cannot read the file: the reader crashed on it (a corrupt file, or not of its format)",
       "NumberOfLines=\"1\" without a <Lines> element: SIGSEGV in vtkXMLDataReader::ReadPieceData"},
      {"fuzz_vtk", "polygons-cut-by-a-header.vtk",
       "{p}: cannot read the file: the reader crashed on it (a corrupt file, or not of its format)",
       "POLYGONS cut short by header lines: SIGSEGV in vtkDataReader::ReadString"},
      {"fuzz_obj", "double-free.obj",
       "{p}: cannot read the file: the reader crashed on it (a corrupt file, or not of its format)",
       "a vertex with two coordinates and faces naming missing vertices: double free in "
       "vtkOBJReader::RequestData",
       // Without ASan the double free goes unnoticed in the reader process and VTK's own
       // error arrives first.
       "{p}: cannot read the file: Error reading file near line 7 while processing the 'f' "
       "command"},
      {"fuzz_nii", "srow-nan.nii",
       "read_image: {p}: the NIfTI header holds a non-finite value (srow)",
       "NaN in srow_x: vnl_svd asserted finite values and abort()ed the process"},
      {"fuzz_nii", "orientation-not-finite-after-conversion.nii",
       "read_image: {p}: cannot read the file: the reader crashed on it (a corrupt file, or not of "
       "its format)",
       "finite header fields whose orientation matrix is not finite: vnl_svd abort()ed the "
       "process"},
      {"fuzz_mha", "element-read-overflow.mha",
       "read_image: {p}: cannot read the file: the reader crashed on it (a corrupt file, or not of "
       "its format)",
       "NDims = 0 with a DimSize: heap-buffer-overflow in MetaImage::M_ReadElementData",
       // Without ASan the overflow may go unnoticed in the reader process.
       "ACCEPTED"},
      {"fuzz_workflow", "comment-bytes-split-a-key.yaml",
       "--set: '`0' is not key.path=value\n"
       "--set: ':\xB8\xF0-aorta/aorta-surface.vtp}?output_dir: ../../out/from-surface?outlets: {}?"
       "volume: {edge_length: 1.0, formats: [vtu, msh, simvascular]}?' is not key.path=value\n"
       "wf.yaml: input: missing: give input (an image), segmentation.input (a mask) or "
       "surface.input (a surface)",
       "an override holding line breaks was quoted as it was: its lines looked like separate "
       "problems"},
      {"fuzz_nrrd", "gzip-error-leaks-in-teem.nrrd",
       "read_image: {p}: cannot read: NRRD: expected 24 bytes but received 0",
       "teem leaked its error strings and gzip state (suppressed: tests/lsan.supp)"},
      {"fuzz_mha", "compressed-error-leaks-in-metaio.mha",
       "",  // read: the leak is on a successful read
       "MetaIO leaked the buffers of MET_UncompressStream (suppressed: tests/lsan.supp)"},
  };
}

// The message the target's code path throws for `path`, "" when it is accepted.
std::string run_target(const std::string& target, const std::string& path) {
  try {
    if (target == "fuzz_workflow") {
      std::ifstream in(path, std::ios::binary);
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      // As workflow_fuzz.cpp: the YAML text, then NUL-separated --set overrides.
      std::vector<std::string> parts;
      for (size_t start = 0;;) {
        const size_t nul = text.find('\0', start);
        parts.push_back(
            text.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
        if (nul == std::string::npos) break;
        start = nul + 1;
      }
      load_workflow_text(parts.front(), "/nonexistent-base", "wf.yaml",
                         {parts.begin() + 1, parts.end()});
    } else if (target == "fuzz_nii" || target == "fuzz_nrrd" || target == "fuzz_mha") {
      read_image(path);
    } else {
      check_mesh(read_surface(path), path);
    }
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const StageError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("foreign exception: ") + e.what();
  }
  return "";
}

class FuzzRegression : public ::testing::TestWithParam<Regression> {};

TEST_P(FuzzRegression, GivesTheOneLineError) {
  const Regression& r = GetParam();
  const fs::path in = fs::path(ARBOR_FUZZ_REGRESSIONS) / r.target / r.file;
  ASSERT_TRUE(fs::exists(in)) << in;
  // Read from a copy, so the message's path is the scratch one.
  const fs::path dir = fs::path(ARBOR_TEST_TMP) / "fuzz_regression" / r.target;
  fs::create_directories(dir);
  const fs::path p = dir / r.file;
  fs::copy_file(in, p, fs::copy_options::overwrite_existing);
  auto with_path = [&](std::string m) {
    for (size_t at = m.find("{p}"); at != std::string::npos; at = m.find("{p}", at))
      m.replace(at, 3, p.string());
    return m;
  };
  const std::string got = run_target(r.target, p.string());
  if (!r.alt.empty() && (r.alt == "ACCEPTED" ? got.empty() : got == with_path(r.alt))) return;
  EXPECT_EQ(got, with_path(r.message)) << "before the fix: " << r.why;
  // One line per problem (a workflow may list several), each naming the file or --set.
  std::stringstream lines(got);
  for (std::string line; std::getline(lines, line);)
    EXPECT_TRUE(line.rfind("wf.yaml", 0) == 0 || line.rfind("--set: ", 0) == 0 ||
                line.rfind(p.string(), 0) == 0 || line.rfind("read_image: ", 0) == 0)
        << line;
}

INSTANTIATE_TEST_SUITE_P(Saved, FuzzRegression, ::testing::ValuesIn(regressions()),
                         [](const ::testing::TestParamInfo<Regression>& i) {
                           std::string n = i.param.target + "_" + i.param.file;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
