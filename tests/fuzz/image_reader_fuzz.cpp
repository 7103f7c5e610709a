// libFuzzer target: read_image() (segmentation/image_io.h) on a file of one format, chosen
// at build time by ARBOR_FUZZ_EXT (".nii", ".nrrd", ".mha"): the header is parsed, the
// announced size checked against the data, the pixels read and converted to float. For
// NIfTI an input that starts with the gzip magic is read as .nii.gz.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "segmentation/image_io.h"

#ifndef ARBOR_FUZZ_EXT
#error "ARBOR_FUZZ_EXT must name the extension, e.g. \".nii\""
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string ext = ARBOR_FUZZ_EXT;
  if (ext == ".nii" && size >= 2 && data[0] == 0x1f && data[1] == 0x8b) ext = ".nii.gz";
  const std::string path = arbor::fuzz::write_input(data, size, ext);
  arbor::fuzz::expect_clean(
      [&] {
        const arbor::GrayImage img = arbor::read_image(path);
        if (static_cast<int64_t>(img.voxels.size()) != img.geometry.num_voxels())
          arbor::fuzz::finding("voxel count does not match the geometry");
      },
      "read_image: " + path + ": ");
  return 0;
}
