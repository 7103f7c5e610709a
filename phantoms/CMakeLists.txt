# arbor::phantoms: synthetic vessel trees whose truth is known (tips, radii, volume), their
# signed distance, images and masks (with label noise), open-ended and scored variants.
# Core, Eigen, nlohmann_json and OpenMP only, so every module's tests take fixtures here
# without linking ITK, VTK or yaml-cpp.
add_library(arbor_phantoms STATIC
  phantom.cpp
  phantom_ends.cpp
  phantom_fov.cpp
  phantom_label_noise.cpp
  phantom_open_ends.cpp
  phantom_pieces.cpp
  phantom_raster.cpp
  phantom_score.cpp)
add_library(arbor::phantoms ALIAS arbor_phantoms)
target_link_libraries(arbor_phantoms PUBLIC arbor::core nlohmann_json::nlohmann_json
                      PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(arbor_phantoms PRIVATE -Wall -Wextra)
