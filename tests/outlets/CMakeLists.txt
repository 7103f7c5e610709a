set(outlets_test_sources
  curvature_test.cpp aicc_test.cpp grow_tip_test.cpp cut_plane_test.cpp find_outlets_test.cpp
  plan_cuts_test.cpp)
set(outlets_test_libs arbor::outlets arbor::core)
# Trees from the phantom generator and real data read by the surface module.
if(TARGET arbor::workflows AND TARGET arbor::surface AND EXISTS "${ARBOR_SOURCE_ROOT}/workflows/phantom.h")
  list(APPEND outlets_test_sources tree_test.cpp aorta_test.cpp)
  list(APPEND outlets_test_libs arbor::workflows arbor::surface)
endif()
arbor_add_test_runner(outlets_tests SOURCES ${outlets_test_sources} LIBS ${outlets_test_libs})
# Speed and memory figures (run by hand; not part of the test suite).
if(TARGET arbor::workflows AND TARGET arbor::surface AND EXISTS "${ARBOR_SOURCE_ROOT}/workflows/phantom.h")
  add_executable(outlets_speed outlets_speed.cpp)
  target_link_libraries(outlets_speed PRIVATE arbor::outlets arbor::workflows arbor::surface)
endif()

include(${CMAKE_CURRENT_LIST_DIR}/capping.cmake)
