#include "segmentation/segment.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/errors.h"
#include "error_of.h"
#include "segmentation/image_io.h"

using namespace arbor;

namespace {

GrayImage blank(int64_t n, float value = 0.0f) {
  GrayImage img;
  img.geometry.size = {n, n, n};
  img.geometry.origin = Eigen::Vector3d(-5, 2, 10);
  img.geometry.spacing = Eigen::Vector3d(0.5, 0.5, 0.75);
  img.voxels.assign(img.geometry.num_voxels(), value);
  return img;
}

void fill_box(GrayImage& img, int i0, int i1, int j0, int j1, int k0, int k1, float v) {
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) img.at(i, j, k) = v;
}

int64_t count(const MaskImage& m) {
  int64_t c = 0;
  for (uint8_t v : m.voxels) c += v;
  return c;
}

template <class E, class F>
void expect_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one with \"" << needle << "\"";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Segment, OtsuRecoversTheObjectOfANoisyTwoLevelImage) {
  GrayImage img = blank(40);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 20.0f);
  int64_t truth = 0;
  std::vector<uint8_t> inside(img.voxels.size(), 0);
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const double r2 =
            (i - 20.0) * (i - 20.0) + (j - 18.0) * (j - 18.0) + (k - 21.0) * (k - 21.0);
        const bool in = r2 <= 10.0 * 10.0;
        inside[img.geometry.index(i, j, k)] = in;
        truth += in;
        img.at(i, j, k) = (in ? 300.0f : 50.0f) + noise(rng);
      }
  const SegmentResult r = segment(img);
  EXPECT_TRUE(r.otsu);
  EXPECT_GT(r.lower, 120.0);
  EXPECT_LT(r.lower, 230.0);
  EXPECT_EQ(r.voxels, count(r.mask));
  int64_t wrong = 0;
  for (size_t i = 0; i < inside.size(); ++i) wrong += inside[i] != r.mask.voxels[i];
  EXPECT_LE(wrong, truth / 1000 + 2) << "truth " << truth << " voxels";
  EXPECT_EQ(r.mask.geometry.size, img.geometry.size);
  EXPECT_EQ(r.mask.geometry.origin, img.geometry.origin);
}

TEST(Segment, SeedKeepsOnlyTheSeededPiece) {
  GrayImage img = blank(30);
  fill_box(img, 2, 12, 2, 12, 2, 12, 100.0f);     // big piece, 1331 voxels
  fill_box(img, 20, 24, 20, 24, 20, 24, 100.0f);  // small piece, 125 voxels
  fill_box(img, 2, 4, 20, 22, 20, 22, 500.0f);    // bright piece outside the window
  SegmentParams p;
  p.lower = 50;
  p.upper = 150;
  const SegmentResult largest = segment(img, p);
  EXPECT_EQ(largest.voxels, 1331);
  EXPECT_EQ(largest.mask.at(5, 5, 5), 1);
  p.seeds = {img.geometry.to_world(Eigen::Vector3d(22, 21, 23))};
  const SegmentResult seeded = segment(img, p);
  EXPECT_EQ(seeded.voxels, 125);
  EXPECT_EQ(seeded.mask.at(22, 22, 22), 1);
  EXPECT_EQ(seeded.mask.at(5, 5, 5), 0);
  EXPECT_FALSE(seeded.otsu);
  EXPECT_DOUBLE_EQ(seeded.lower, 50);
  EXPECT_DOUBLE_EQ(seeded.upper, 150);
  // Both pieces with two seeds.
  p.seeds.push_back(img.geometry.to_world(Eigen::Vector3d(3, 3, 3)));
  EXPECT_EQ(segment(img, p).voxels, 1331 + 125);
}

TEST(Segment, LargestComponentIsFaceConnected) {
  GrayImage img = blank(20);
  fill_box(img, 2, 6, 2, 6, 2, 6, 10.0f);        // 125 voxels
  img.at(7, 7, 7) = 10.0f;                       // touches the cube only at a corner
  fill_box(img, 12, 14, 12, 14, 12, 14, 10.0f);  // 27 voxels
  SegmentParams p;
  p.lower = 5;
  p.fill_holes = false;
  EXPECT_EQ(segment(img, p).voxels, 125);
  p.largest_component = false;
  EXPECT_EQ(segment(img, p).voxels, 125 + 1 + 27);
}

TEST(Segment, FillsACavityButNotAChannelOpenToTheBorder) {
  GrayImage img = blank(24);
  fill_box(img, 4, 16, 4, 16, 4, 16, 1.0f);
  fill_box(img, 7, 13, 7, 13, 7, 13, 0.0f);  // 343-voxel cavity inside a 13³ cube
  SegmentParams p;
  p.lower = 0.5;
  const int64_t shell = 13 * 13 * 13 - 343;
  EXPECT_EQ(segment(img, p).voxels, 13 * 13 * 13);
  p.fill_holes = false;
  EXPECT_EQ(segment(img, p).voxels, shell);
  // A 1-voxel channel from the cavity through the wall (to x = 16 and beyond).
  for (int i = 14; i <= 16; ++i) img.at(i, 10, 10) = 0.0f;
  p.fill_holes = true;
  EXPECT_EQ(segment(img, p).voxels, shell - 3);
}

TEST(Segment, OnlyUpperBoundUsesTheImageMinimum) {
  GrayImage img = blank(10, 5.0f);
  fill_box(img, 2, 4, 2, 4, 2, 4, -3.0f);
  SegmentParams p;
  p.upper = 0.0;
  const SegmentResult r = segment(img, p);
  EXPECT_EQ(r.voxels, 27);
  EXPECT_DOUBLE_EQ(r.lower, -3.0);
}

// One test per bad input (docs/errors.md), each with its exact message.
namespace {
using test::error_of;
GrayImage box_image() {
  GrayImage img = blank(10);
  fill_box(img, 2, 4, 2, 4, 2, 4, 100.0f);
  return img;
}
}  // namespace

TEST(SegmentBadInput, LowerAboveUpper) {
  SegmentParams p;
  p.lower = 50;
  p.upper = 10;
  EXPECT_EQ(error_of<InvalidInput>([&] { segment(box_image(), p); }),
            "segment: lower threshold 50 is above upper threshold 10");
}

TEST(SegmentBadInput, SeedOutsideTheImage) {
  SegmentParams p;
  p.lower = 50;
  p.upper = 150;
  p.seeds = {Eigen::Vector3d(100, 100, 100)};
  // index = ((100+5)/0.5, (100-2)/0.5, (100-10)/0.75) = (210, 196, 120)
  EXPECT_EQ(error_of<InvalidInput>([&] { segment(box_image(), p); }),
            "segment: seed 0 at (100, 100, 100) lies outside the image (voxel index (210, 196, "
            "120), size 10x10x10)");
}

TEST(SegmentBadInput, SeedOutsideTheThreshold) {
  const GrayImage img = box_image();
  SegmentParams p;
  p.lower = 50;
  p.upper = 150;
  p.seeds = {img.geometry.to_world(Eigen::Vector3d(3, 3, 3)),
             img.geometry.to_world(Eigen::Vector3d(8, 8, 8))};
  EXPECT_EQ(error_of<InvalidInput>([&] { segment(img, p); }),
            "segment: seed 1 at (-1, 6, 16) (voxel index (8, 8, 8)) has value 0 outside the "
            "threshold [50, 150]");
}

TEST(SegmentBadInput, ThresholdSelectsNothingIsAStageError) {
  SegmentParams p;
  p.lower = 200;
  p.upper = 300;
  EXPECT_EQ(error_of<StageError>([&] { segment(box_image(), p); }),
            "segment: threshold [200, 300] selects no voxel of the image range [0, 100]");
}

TEST(SegmentBadInput, NanThreshold) {
  SegmentParams p;
  p.lower = std::nan("");
  p.upper = 300;
  EXPECT_EQ(error_of<InvalidInput>([&] { segment(box_image(), p); }),
            "segment: threshold bounds must be finite numbers");
}

TEST(SegmentBadInput, VoxelCountNotMatchingGeometry) {
  GrayImage broken = box_image();
  broken.voxels.resize(3);
  EXPECT_EQ(error_of<InvalidInput>([&] { segment(broken, {}); }),
            "segment: the image is empty or its voxels (3) do not match its size 10x10x10");
}

TEST(Segment, RealAortaLevelSet) {
  const std::string path = std::string(ARBOR_DATA_DIR) + "/vmtk-aorta/aorta-final-levelset.mha";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const GrayImage img = read_image(path);
  SegmentParams p;
  p.upper = -1e-6;  // level set: negative inside the vessel
  p.fill_holes = false;
  p.largest_component = false;
  const SegmentResult all = segment(img, p);
  p.largest_component = true;
  const SegmentResult largest = segment(img, p);
  EXPECT_NEAR(static_cast<double>(all.voxels), 11590.0, 115.9);
  EXPECT_EQ(largest.voxels, all.voxels) << "more than one component";
  p.fill_holes = true;
  const SegmentResult filled = segment(img, p);
  EXPECT_GE(filled.voxels, largest.voxels);
  EXPECT_NEAR(static_cast<double>(filled.voxels), 11590.0, 115.9);
}
