# Tests of truncation, capping and outlet labelling; included from tests/outlets/CMakeLists.txt.
arbor_add_test_runner(outlets_capping_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/truncate_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/band_remesh_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/cap_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/label_outlets_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/capping_tree_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/open_ends_test.cpp
  LIBS arbor::outlets_capping arbor::checks arbor::core)
# Phantom trees (Y, trifurcation) through marching cubes, when those modules are built.
if(TARGET arbor::workflows AND TARGET arbor::surface
   AND EXISTS "${ARBOR_SOURCE_ROOT}/workflows/phantom.h" AND EXISTS "${ARBOR_SOURCE_ROOT}/surface/extract.h")
  target_link_libraries(outlets_capping_tests PRIVATE arbor::workflows arbor::surface)
  # The phantom trees with a hundred tips find their tips with find_outlets.
  if(TARGET arbor::outlets)
    target_link_libraries(outlets_capping_tests PRIVATE arbor::outlets)
  endif()
  target_compile_definitions(outlets_capping_tests PRIVATE ARBOR_CAPPING_PHANTOM_TESTS=1)
  # The phantom families of real anatomy (workflows/phantom_families.h).
  target_sources(outlets_capping_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/anatomy_test.cpp)
endif()
