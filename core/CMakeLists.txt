add_library(arbor_core
  atomic_file.cpp
  boundary_loops.cpp
  components.cpp
  format.cpp
  geometry.cpp
  isolate.cpp
  log.cpp
  mesh_check.cpp
  orientation.cpp
  plane_geometry.cpp
  select.cpp
  shapes.cpp
  topology.cpp
  tri_mesh.cpp
  vertex_grid.cpp
  volume_smooth.cpp)
add_library(arbor::core ALIAS arbor_core)
target_include_directories(arbor_core PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_core PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(arbor_core PRIVATE -Wall -Wextra)

# Linked into executables only (it replaces the global operator new): see the file.
# Off in sanitizer and fuzz builds (ARBOR_HUGE_PAGE_NEW): the target is then empty.
if(ARBOR_HUGE_PAGE_NEW)
  add_library(arbor_huge_page_new OBJECT huge_page_new.cpp)
  target_compile_options(arbor_huge_page_new PRIVATE -Wall -Wextra)
else()
  add_library(arbor_huge_page_new INTERFACE)
endif()
add_library(arbor::huge_page_new ALIAS arbor_huge_page_new)
