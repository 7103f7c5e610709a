# Truncation, capping and outlet labelling (DESIGN.md §3 steps 8–9), included from
# outlets/CMakeLists.txt: a library of its own so that CGAL stays out of arbor::outlets.
find_package(CGAL REQUIRED)
add_library(arbor_outlets_capping
  ${CMAKE_CURRENT_LIST_DIR}/band_operations.cpp
  ${CMAKE_CURRENT_LIST_DIR}/band_remesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/truncate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/truncate_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/truncate_rim.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cap.cpp
  ${CMAKE_CURRENT_LIST_DIR}/label_outlets.cpp
  ${CMAKE_CURRENT_LIST_DIR}/outlet_stage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plan_cuts.cpp
  ${CMAKE_CURRENT_LIST_DIR}/truncate_and_cap.cpp)
add_library(arbor::outlets_capping ALIAS arbor_outlets_capping)
target_link_libraries(arbor_outlets_capping PUBLIC arbor::core arbor::outlets PRIVATE arbor::checks CGAL::CGAL OpenMP::OpenMP_CXX)
target_compile_options(arbor_outlets_capping PRIVATE -Wall -Wextra)
