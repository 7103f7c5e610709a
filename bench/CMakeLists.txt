# Benchmark programs: they print figures (time per stage, triangles per second, peak
# memory); they are not tests. Run them with scripts/bench.sh.
add_executable(image_bench image_bench.cpp)
target_link_libraries(image_bench PRIVATE arbor::workflows arbor::segmentation arbor::surface
                      OpenMP::OpenMP_CXX arbor::huge_page_new)

add_executable(outlets_bench outlets_bench.cpp)
target_include_directories(outlets_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(outlets_bench PRIVATE arbor::workflows arbor::outlets arbor::outlets_capping
                      arbor::surface OpenMP::OpenMP_CXX arbor::huge_page_new)

find_package(CGAL REQUIRED)
include(CGAL_Eigen3_support)
add_executable(skeleton_bench skeleton_bench.cpp)
target_include_directories(skeleton_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(skeleton_bench PRIVATE arbor::workflows arbor::surface CGAL::CGAL
                      CGAL::Eigen3_support Eigen3::Eigen arbor::huge_page_new)

# Sensitivity / precision on the phantom families of real anatomy, through the CLI.
if(EXISTS "${ARBOR_SOURCE_ROOT}/workflows/phantom_families.h")
  add_executable(anatomy_bench anatomy_bench.cpp)
  target_link_libraries(anatomy_bench PRIVATE arbor::workflows arbor::surface arbor::huge_page_new)
  add_dependencies(anatomy_bench arbormesh)
endif()

# The commands as the user runs them (file in, file out), beside the in-memory figures.
find_package(VTK 9.1 REQUIRED COMPONENTS IOXML)
add_executable(command_bench command_bench.cpp)
target_include_directories(command_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(command_bench PRIVATE arbor::workflows arbor::surface arbor::segmentation arbor::volume
                      VTK::IOXML arbor::huge_page_new)
target_compile_definitions(command_bench PRIVATE ARBORMESH_EXE="$<TARGET_FILE:arbormesh>")
add_dependencies(command_bench arbormesh)
