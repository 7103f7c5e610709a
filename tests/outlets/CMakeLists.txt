set(outlets_test_sources
  curvature_test.cpp aicc_test.cpp grow_tip_test.cpp cut_plane_test.cpp find_outlets_test.cpp
  refine_coarse_test.cpp flat_end_test.cpp oblique_flat_end_test.cpp search_smoothing_test.cpp)
# Trees from the phantom generator (marching cubes of their distance: the surface module)
# and real data read by the surface module.
list(APPEND outlets_test_sources tree_test.cpp aorta_test.cpp)
set(outlets_test_libs arbor::outlets arbor::core arbor::phantoms arbor::surface)
arbor_add_test_runner(outlets_tests SOURCES ${outlets_test_sources} LIBS ${outlets_test_libs})
# Speed and memory figures (run by hand; not part of the test suite).
add_executable(outlets_speed outlets_speed.cpp)
target_link_libraries(outlets_speed PRIVATE arbor::outlets arbor::phantoms arbor::surface)

include(${CMAKE_CURRENT_LIST_DIR}/capping.cmake)
