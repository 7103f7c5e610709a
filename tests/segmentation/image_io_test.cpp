#include "segmentation/image_io.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/errors.h"

namespace fs = std::filesystem;
using namespace arbor;

namespace {

std::string tmp_dir(const std::string& name) {
  const fs::path d = fs::path(ARBOR_TEST_TMP) / "segmentation" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void expect_io_error_fwd(const std::string& path, const std::string& needle) {
  try {
    arbor::read_image(path);
    ADD_FAILURE() << "no exception for " << path;
  } catch (const arbor::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

ImageGeometry test_geometry() {
  ImageGeometry g;
  g.size = {13, 11, 7};
  g.origin = Eigen::Vector3d(12.5, -30.25, 101.75);
  g.spacing = Eigen::Vector3d(0.8789, 0.6, 1.5001);
  g.direction = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  return g;
}

GrayImage test_image() {
  GrayImage img;
  img.geometry = test_geometry();
  img.voxels.resize(img.geometry.num_voxels());
  for (int64_t k = 0; k < img.geometry.size[2]; ++k)
    for (int64_t j = 0; j < img.geometry.size[1]; ++j)
      for (int64_t i = 0; i < img.geometry.size[0]; ++i)
        img.at(i, j, k) = static_cast<float>(i + 20 * j - 300 * k) + 0.25f;
  return img;
}

void expect_same_geometry(const ImageGeometry& a, const ImageGeometry& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.size[i], b.size[i]) << "axis " << i;
  EXPECT_LT((a.origin - b.origin).cwiseAbs().maxCoeff(), tol) << a.origin.transpose() << " vs " << b.origin.transpose();
  EXPECT_LT((a.spacing - b.spacing).cwiseAbs().maxCoeff(), tol) << a.spacing.transpose() << " vs " << b.spacing.transpose();
  EXPECT_LT((a.direction - b.direction).cwiseAbs().maxCoeff(), 1e-6) << a.direction << "\nvs\n" << b.direction;
}

}  // namespace

TEST(ImageIo, FloatRoundTripEveryFormatKeepsGeometryAndValues) {
  const std::string dir = tmp_dir("roundtrip_float");
  const GrayImage img = test_image();
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".mha"}) {
    const std::string path = dir + "/img" + ext;
    write_image(img, path);
    ASSERT_TRUE(fs::exists(path)) << path;
    const GrayImage back = read_image(path);
    SCOPED_TRACE(ext);
    expect_same_geometry(img.geometry, back.geometry, 1e-5);
    ASSERT_EQ(back.voxels.size(), img.voxels.size());
    for (size_t i = 0; i < img.voxels.size(); ++i) ASSERT_EQ(back.voxels[i], img.voxels[i]) << "voxel " << i;
  }
  // No temporary file left beside the outputs.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 4);
}

TEST(ImageIo, MaskRoundTripEveryFormat) {
  const std::string dir = tmp_dir("roundtrip_mask");
  MaskImage m;
  m.geometry = test_geometry();
  m.voxels.resize(m.geometry.num_voxels());
  std::mt19937 rng(7);
  int64_t ones = 0;
  for (auto& v : m.voxels) ones += (v = static_cast<uint8_t>(rng() % 3 == 0));
  ASSERT_GT(ones, 100);
  for (const char* ext : {".nii", ".nii.gz", ".nrrd", ".mha"}) {
    const std::string path = dir + "/mask" + ext;
    write_mask(m, path);
    const MaskImage back = read_mask(path);
    SCOPED_TRACE(ext);
    expect_same_geometry(m.geometry, back.geometry, 1e-5);
    EXPECT_EQ(back.voxels, m.voxels);
  }
}

TEST(ImageIo, ReadMaskMapsNonzeroToOne) {
  const std::string dir = tmp_dir("nonzero");
  GrayImage img = test_image();  // values like -1799.75 … 212.25, one zero-free set
  img.voxels[5] = 0.0f;
  write_image(img, dir + "/g.nrrd");
  const MaskImage m = read_mask(dir + "/g.nrrd");
  int64_t ones = 0;
  for (uint8_t v : m.voxels) {
    ASSERT_LE(v, 1);
    ones += v;
  }
  EXPECT_EQ(ones, static_cast<int64_t>(img.voxels.size()) - 1);
  EXPECT_EQ(m.voxels[5], 0);
}

TEST(ImageIo, DicomSeriesRoundTripKeepsGeometryAndValues) {
  const std::string dir = tmp_dir("dicom");
  GrayImage img = test_image();
  for (auto& v : img.voxels) v = std::round(v);  // CT-like integers
  write_dicom_series(img, dir);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".dcm";
  EXPECT_EQ(files, img.geometry.size[2]);
  const GrayImage back = read_image(dir);
  expect_same_geometry(img.geometry, back.geometry, 1e-4);
  ASSERT_EQ(back.voxels.size(), img.voxels.size());
  for (size_t i = 0; i < img.voxels.size(); ++i) ASSERT_EQ(back.voxels[i], img.voxels[i]) << "voxel " << i;
  // One slice as a file, with and without extension.
  const std::string single = tmp_dir("dicom_single") + "/slice3";
  fs::copy_file(dir + "/IM_0003.dcm", single);
  for (const std::string& path : {dir + "/IM_0003.dcm", single}) {
    const GrayImage s = read_image(path);
    ASSERT_EQ(s.geometry.size[0], img.geometry.size[0]);
    ASSERT_EQ(s.geometry.size[1], img.geometry.size[1]);
    ASSERT_EQ(s.geometry.size[2], 1);
    EXPECT_LT((s.geometry.origin - img.geometry.to_world(Eigen::Vector3d(0, 0, 2))).norm(), 1e-4);
    EXPECT_EQ(s.at(4, 5, 0), img.at(4, 5, 2));
  }
}

TEST(ImageIo, DicomLeftHandedDirectionKeepsWorldPositions) {
  const std::string dir = tmp_dir("dicom_left");
  GrayImage img = test_image();
  for (auto& v : img.voxels) v = std::round(v);
  img.geometry.direction = Eigen::Vector3d(1, 1, -1).asDiagonal();  // det = -1
  write_dicom_series(img, dir);
  const GrayImage back = read_image(dir);
  const ImageGeometry& g = img.geometry;
  ASSERT_EQ(back.geometry.size, g.size);
  EXPECT_NEAR(back.geometry.direction.determinant(), 1.0, 1e-9);
  // Every voxel is found at the same world position with the same value (z reversed).
  for (int64_t k = 0; k < g.size[2]; ++k)
    for (int64_t j = 0; j < g.size[1]; ++j)
      for (int64_t i = 0; i < g.size[0]; ++i) {
        const Eigen::Vector3d w = g.to_world(Eigen::Vector3d(double(i), double(j), double(k)));
        const Eigen::Vector3d c = back.geometry.to_index(w);
        const Eigen::Vector3d r = c.array().round();
        ASSERT_LT((c - r).cwiseAbs().maxCoeff(), 1e-4);
        ASSERT_EQ(back.at(int64_t(r[0]), int64_t(r[1]), int64_t(r[2])), img.at(i, j, k));
      }
}

TEST(ImageIo, ReadsDetachedHeaders) {
  const std::string dir = tmp_dir("detached");
  const float data[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  {
    std::ofstream raw(dir + "/v.raw", std::ios::binary);
    raw.write(reinterpret_cast<const char*>(data), sizeof data);
  }
  {
    std::ofstream h(dir + "/v.mhd");
    h << "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\n"
         "ElementSpacing = 0.5 0.7 1.25\nOffset = 1 2 3\nTransformMatrix = -1 0 0 0 -1 0 0 0 1\n"
         "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementDataFile = v.raw\n";
  }
  {
    std::ofstream h(dir + "/v.nhdr");
    h << "NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\nsizes: 2 2 2\n"
         "space directions: (-0.5,0,0) (0,-0.7,0) (0,0,1.25)\nspace origin: (1,2,3)\nendian: little\n"
         "encoding: raw\ndata file: v.raw\n";
  }
  for (const char* name : {"/v.mhd", "/v.nhdr"}) {
    SCOPED_TRACE(name);
    const GrayImage img = read_image(dir + name);
    ASSERT_EQ(img.voxels.size(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(img.voxels[i], data[i]);
    EXPECT_LT((img.geometry.spacing - Eigen::Vector3d(0.5, 0.7, 1.25)).norm(), 1e-9);
    EXPECT_LT((img.geometry.origin - Eigen::Vector3d(1, 2, 3)).norm(), 1e-9);
    EXPECT_LT((img.geometry.direction - Eigen::Matrix3d(Eigen::Vector3d(-1, -1, 1).asDiagonal())).norm(), 1e-9);
  }
  // The raw file cut short: an error naming the header, not garbage.
  std::filesystem::resize_file(dir + "/v.raw", 12);
  expect_io_error_fwd(dir + "/v.mhd", "truncated data");
}

TEST(ImageIo, DicomRescaleSlopeKeepsValuesToHalfASlope) {
  const std::string dir = tmp_dir("dicom_slope");
  const GrayImage img = test_image();  // values with a .25 fraction
  write_dicom_series(img, dir, 0.5);
  const GrayImage back = read_image(dir);
  ASSERT_EQ(back.voxels.size(), img.voxels.size());
  double max_err = 0;
  for (size_t i = 0; i < img.voxels.size(); ++i) max_err = std::max(max_err, std::abs(double(back.voxels[i]) - img.voxels[i]));
  EXPECT_LE(max_err, 0.25 + 1e-6);
  EXPECT_GE(max_err, 0.2);  // values x.25 cannot be stored exactly with slope 0.5
}

TEST(ImageIo, DicomPicksTheLargestSeriesOrTheNamedOne) {
  const std::string dir = tmp_dir("dicom_two");
  GrayImage big = test_image();
  for (auto& v : big.voxels) v = std::round(v);
  GrayImage small = big;
  small.geometry.size[2] = 3;
  small.voxels.resize(small.geometry.num_voxels());
  write_dicom_series(big, dir + "/a");
  write_dicom_series(small, dir + "/b");
  for (const auto& e : fs::directory_iterator(dir + "/b"))
    fs::copy_file(e.path(), dir + "/a/small_" + e.path().filename().string());
  const GrayImage back = read_image(dir + "/a");
  EXPECT_EQ(back.geometry.size[2], 7);
  EXPECT_THROW(
      {
        try {
          read_image(dir + "/a", "1.2.3.4.5.6.7");
        } catch (const IoError& e) {
          EXPECT_NE(std::string(e.what()).find("no DICOM series with uid 1.2.3.4.5.6.7"), std::string::npos) << e.what();
          throw;
        }
      },
      IoError);
}

namespace {
template <class F>
void expect_io_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected IoError with \"" << needle << "\"";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(ImageIo, Errors) {
  const std::string dir = tmp_dir("errors");
  expect_io_error([&] { read_image(dir + "/missing.nii.gz"); }, "missing.nii.gz: no such file or folder");
  { std::ofstream(dir + "/a.xyz") << "hello"; }
  expect_io_error([&] { read_image(dir + "/a.xyz"); }, "a.xyz: unsupported extension \".xyz\"");
  { std::ofstream(dir + "/bad.nii") << "this is not a nifti file at all"; }
  expect_io_error([&] { read_image(dir + "/bad.nii"); }, "bad.nii: not a readable");
  { std::ofstream(dir + "/bad.mha") << "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n12"; }
  expect_io_error([&] { read_image(dir + "/bad.mha"); }, "bad.mha: cannot read: truncated data");
  {
    // A valid NIfTI cut in half.
    write_image(test_image(), dir + "/cut.nii");
    const auto n = fs::file_size(dir + "/cut.nii");
    fs::resize_file(dir + "/cut.nii", n / 2);
  }
  expect_io_error([&] { read_image(dir + "/cut.nii"); }, "cut.nii: cannot read");
  fs::create_directories(dir + "/empty");
  { std::ofstream(dir + "/empty/notes.txt") << "no dicom here"; }
  expect_io_error([&] { read_image(dir + "/empty"); }, "the folder holds no DICOM series");
  const GrayImage img = test_image();
  expect_io_error([&] { write_image(img, dir + "/out.xyz"); }, "unsupported extension \".xyz\"");
  { std::ofstream(dir + "/plain-file") << "x"; }  // a folder cannot be made through a file
  expect_io_error([&] { write_image(img, dir + "/plain-file/out.nii"); }, "cannot create the output folder");
  EXPECT_FALSE(fs::exists(dir + "/out.xyz"));
  GrayImage broken = img;
  broken.voxels.pop_back();
  EXPECT_THROW(write_image(broken, dir + "/b.nii"), InvalidInput);
  EXPECT_THROW(write_dicom_series(img, dir + "/d0", 0.0), InvalidInput);
  GrayImage skew = img;
  skew.geometry.direction(0, 1) = 0.3;
  try {
    write_dicom_series(skew, dir + "/d2");
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("the image direction is not orthonormal"), std::string::npos) << e.what();
  }
  GrayImage hot = img;
  hot.voxels[3] = 1e6f;
  try {
    write_dicom_series(hot, dir + "/d1");
    ADD_FAILURE() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("voxel (3, 0, 0) value 1000000 does not fit int16"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, RealAortaGeometry) {
  const std::string path = std::string(ARBOR_DATA_DIR) + "/vmtk-aorta/aorta.mha";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const GrayImage img = read_image(path);
  EXPECT_EQ(img.geometry.size[0], 157);
  EXPECT_EQ(img.geometry.size[1], 393);
  EXPECT_EQ(img.geometry.size[2], 34);
  EXPECT_NEAR(img.geometry.spacing[0], 0.8789, 1e-3);
  EXPECT_NEAR(img.geometry.spacing[1], 0.8789, 1e-3);
  EXPECT_NEAR(img.geometry.spacing[2], 1.5001, 1e-3);
  const Eigen::Matrix3d want = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  EXPECT_LT((img.geometry.direction - want).cwiseAbs().maxCoeff(), 1e-6) << img.geometry.direction;
}
