# Automatic outlet identification (DESIGN.md §3 steps 1–7): core, Eigen and OpenMP only.
add_library(arbor_outlets
  aicc.cpp
  aneurysm_dome.cpp
  curvature.cpp
  cut_plane.cpp
  find_outlets.cpp
  flat_end.cpp
  oblique_flat_end.cpp
  grow_tip.cpp
  open_ends.cpp
  refine_coarse.cpp
  search_smoothing.cpp
  tip_context.cpp)
add_library(arbor::outlets ALIAS arbor_outlets)
target_include_directories(arbor_outlets PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_outlets PUBLIC arbor::core Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(arbor_outlets PRIVATE -Wall -Wextra)

# Truncation, capping and labels (CGAL confined there).
include(${CMAKE_CURRENT_LIST_DIR}/capping.cmake)
