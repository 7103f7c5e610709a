#include "volume/volume_formats.h"

#include <gtest/gtest.h>

#include "core/errors.h"

namespace arbor {
namespace {

TEST(VolumeFormats, ParsesAListInOrder) {
  using F = VolumeFormat;
  EXPECT_EQ(parse_volume_formats("vtu,msh,simvascular"),
            (std::vector<F>{F::vtu, F::msh, F::simvascular}));
  EXPECT_EQ(parse_volume_formats("msh"), (std::vector<F>{F::msh}));
  EXPECT_EQ(parse_volume_formats(" SimVascular , vtu ,vtu"),
            (std::vector<F>{F::simvascular, F::vtu}));
  EXPECT_EQ(volume_format_name(F::simvascular), "simvascular");
  EXPECT_EQ(parse_volume_formats("vtu,OpenFOAM"), (std::vector<F>{F::vtu, F::openfoam}));
  EXPECT_EQ(volume_format_name(F::openfoam), "openfoam");
}

TEST(VolumeFormats, UnknownOrEmptyNamesAreInvalidInput) {
  try {
    parse_volume_formats("vtu,stl");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("'stl'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(known: vtu, msh, simvascular, openfoam)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_volume_formats(""), InvalidInput);
  EXPECT_THROW(parse_volume_formats("vtu,,msh"), InvalidInput);
  EXPECT_THROW(parse_volume_formats("vtu,"), InvalidInput);
}

}  // namespace
}  // namespace arbor
