#include "segmentation/image_io.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/errors.h"
#include "error_of.h"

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
  EXPECT_LT((a.origin - b.origin).cwiseAbs().maxCoeff(), tol)
      << a.origin.transpose() << " vs " << b.origin.transpose();
  EXPECT_LT((a.spacing - b.spacing).cwiseAbs().maxCoeff(), tol)
      << a.spacing.transpose() << " vs " << b.spacing.transpose();
  EXPECT_LT((a.direction - b.direction).cwiseAbs().maxCoeff(), 1e-6) << a.direction << "\nvs\n"
                                                                     << b.direction;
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
    for (size_t i = 0; i < img.voxels.size(); ++i)
      ASSERT_EQ(back.voxels[i], img.voxels[i]) << "voxel " << i;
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
  for (size_t i = 0; i < img.voxels.size(); ++i)
    ASSERT_EQ(back.voxels[i], img.voxels[i]) << "voxel " << i;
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
         "space directions: (-0.5,0,0) (0,-0.7,0) (0,0,1.25)\nspace origin: (1,2,3)\nendian: "
         "little\n"
         "encoding: raw\ndata file: v.raw\n";
  }
  for (const char* name : {"/v.mhd", "/v.nhdr"}) {
    SCOPED_TRACE(name);
    const GrayImage img = read_image(dir + name);
    ASSERT_EQ(img.voxels.size(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(img.voxels[i], data[i]);
    EXPECT_LT((img.geometry.spacing - Eigen::Vector3d(0.5, 0.7, 1.25)).norm(), 1e-9);
    EXPECT_LT((img.geometry.origin - Eigen::Vector3d(1, 2, 3)).norm(), 1e-9);
    EXPECT_LT(
        (img.geometry.direction - Eigen::Matrix3d(Eigen::Vector3d(-1, -1, 1).asDiagonal())).norm(),
        1e-9);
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
  for (size_t i = 0; i < img.voxels.size(); ++i)
    max_err = std::max(max_err, std::abs(double(back.voxels[i]) - img.voxels[i]));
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
          EXPECT_NE(std::string(e.what()).find("no DICOM series with uid 1.2.3.4.5.6.7"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      IoError);
}

namespace {
using test::error_of;
std::string read_error(const std::string& path) {
  return error_of<IoError>([&] { read_image(path); });
}
}  // namespace

// One test per bad input (docs/errors.md), each with its exact message.
TEST(ImageIoBadInput, MissingFile) {
  const std::string p = tmp_dir("errors_missing") + "/missing.nii.gz";
  EXPECT_EQ(read_error(p), "read_image: " + p + ": no such file or folder");
}

TEST(ImageIoBadInput, UnsupportedExtension) {
  const std::string p = tmp_dir("errors_ext") + "/a.xyz";
  { std::ofstream(p) << "hello"; }
  EXPECT_EQ(read_error(p), "read_image: " + p +
                               ": unsupported extension \".xyz\" (use .nii, .nii.gz, .nrrd, .nhdr, "
                               ".mha, .mhd, .dcm or a DICOM folder)");
}

TEST(ImageIoBadInput, GarbageNifti) {
  const std::string p = tmp_dir("errors_garbage") + "/bad.nii";
  { std::ofstream(p) << "this is not a nifti file at all"; }
  EXPECT_EQ(read_error(p), "read_image: " + p +
                               ": not a readable NiftiImageIO file (corrupt or of another format)");
}

TEST(ImageIoBadInput, MetaImageWithTruncatedData) {
  const std::string p = tmp_dir("errors_mha") + "/bad.mha";
  {
    std::ofstream(p) << "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = "
                        "MET_FLOAT\nElementDataFile = LOCAL\n12";
  }
  EXPECT_EQ(read_error(p), "read_image: " + p + ": cannot read: truncated data (" +
                               std::to_string(fs::file_size(p)) + " bytes in " + p +
                               ", the header announces 256 bytes of pixels)");
}

TEST(ImageIoBadInput, TruncatedNifti) {
  const std::string p = tmp_dir("errors_cut") + "/cut.nii";
  write_image(test_image(), p);
  fs::resize_file(p, fs::file_size(p) / 2);
  EXPECT_EQ(read_error(p), "read_image: " + p + ": cannot read: truncated data (" +
                               std::to_string(fs::file_size(p)) +
                               " bytes, header and pixels need at least " +
                               std::to_string(13 * 11 * 7 * 4 + 348) + ")");
}

TEST(ImageIoBadInput, FolderWithoutDicom) {
  const std::string dir = tmp_dir("errors_empty");
  { std::ofstream(dir + "/notes.txt") << "no dicom here"; }
  EXPECT_EQ(
      read_error(dir),
      "read_image: " + dir + ": the folder holds no DICOM series (no readable DICOM image file)");
}

TEST(ImageIoBadInput, WriteUnsupportedExtension) {
  const std::string dir = tmp_dir("errors_write_ext");
  EXPECT_EQ(error_of<IoError>([&] { write_image(test_image(), dir + "/out.xyz"); }),
            "write_image: " + dir +
                "/out.xyz: unsupported extension \".xyz\" (use .nii, .nii.gz, .nrrd or .mha)");
  EXPECT_FALSE(fs::exists(dir + "/out.xyz"));
}

TEST(ImageIoBadInput, WriteThroughAPlainFile) {
  const std::string dir = tmp_dir("errors_write_dir");
  { std::ofstream(dir + "/plain-file") << "x"; }  // a folder cannot be made through a file
  const std::string msg =
      error_of<IoError>([&] { write_image(test_image(), dir + "/plain-file/out.nii"); });
  EXPECT_EQ(
      msg.rfind(dir + "/plain-file/out.nii: cannot create the output folder " + dir + "/plain-file",
                0),
      0u)
      << msg;
}

TEST(ImageIoBadInput, WriteVoxelCountNotMatchingGeometry) {
  GrayImage broken = test_image();
  broken.voxels.pop_back();
  const std::string p = tmp_dir("errors_count") + "/b.nii";
  EXPECT_EQ(error_of<InvalidInput>([&] { write_image(broken, p); }),
            "write_image: " + p + ": 1000 voxels for a geometry of 1001");
}

TEST(ImageIoBadInput, DicomZeroRescaleSlope) {
  const std::string dir = tmp_dir("errors_d0") + "/d0";
  EXPECT_EQ(error_of<InvalidInput>([&] { write_dicom_series(test_image(), dir, 0.0); }),
            "write_dicom_series: " + dir + ": rescale slope 0 must be positive");
}

TEST(ImageIoBadInput, DicomSkewDirection) {
  GrayImage skew = test_image();
  skew.geometry.direction(0, 1) = 0.3;
  const std::string dir = tmp_dir("errors_d2") + "/d2";
  EXPECT_EQ(error_of<InvalidInput>([&] { write_dicom_series(skew, dir); }),
            "write_dicom_series: " + dir + ": the image direction is not orthonormal");
}

TEST(ImageIoBadInput, DicomValueOutsideInt16) {
  GrayImage hot = test_image();
  hot.voxels[3] = 1e6f;
  const std::string dir = tmp_dir("errors_d1") + "/d1";
  EXPECT_EQ(error_of<InvalidInput>([&] { write_dicom_series(hot, dir); }),
            "write_dicom_series: " + dir +
                ": voxel (3, 0, 0) value 1000000 does not fit int16 with rescale slope 1");
}

// Found by fuzzing (tests/fuzz/image_reader_fuzz.cpp): a header may announce any size,
// and ITK allocated it before reading (out of memory, or std::bad_alloc reaching the CLI).
TEST(ImageIoBadInput, NrrdAnnouncingMoreVoxelsThanArbormeshReads) {
  const std::string p = tmp_dir("errors_huge_nrrd") + "/huge.nrrd";
  {
    std::ofstream(p) << "NRRD0004\ntype: float\ndimension: 3\nsizes: 2000 2000 2000\nendian: "
                        "little\nencoding: raw\n\n0123";
  }
  EXPECT_EQ(read_error(p),
            "read_image: " + p +
                ": the header announces 8000000000 voxels, more than arbormesh reads (2^31)");
}

TEST(ImageIoBadInput, CompressedMetaImageAnnouncingMoreThanTheFileCanHold) {
  const std::string p = tmp_dir("errors_huge_mha") + "/huge.mha";
  {
    std::ofstream(p)
        << "ObjectType = Image\nNDims = 3\nDimSize = 1000 1000 100\nElementType = MET_FLOAT\n"
           "CompressedData = True\nCompressedDataSize = 4\nElementDataFile = LOCAL\nxxxx";
  }
  EXPECT_EQ(
      read_error(p),
      "read_image: " + p +
          ": cannot read: the header announces 400000000 bytes of pixels, more than a file of " +
          std::to_string(fs::file_size(p)) + " bytes can hold");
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
