# Automatic outlet identification (DESIGN.md §3 steps 1–7): core, Eigen and OpenMP only.
add_library(arbor_outlets
  curvature.cpp)
add_library(arbor::outlets ALIAS arbor_outlets)
target_include_directories(arbor_outlets PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_outlets PUBLIC arbor::core Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(arbor_outlets PRIVATE -Wall -Wextra)
