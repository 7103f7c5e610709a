# Tests of truncation, capping and outlet labelling; included from tests/outlets/CMakeLists.txt.
arbor_add_test_runner(outlets_capping_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/truncate_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/band_remesh_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/cap_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/label_outlets_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/capping_tree_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/open_ends_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/plan_cuts_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/outlet_stage_test.cpp
  LIBS arbor::outlets_capping arbor::checks arbor::core)
# Phantom trees (Y, trifurcation) through marching cubes; the trees with a hundred tips
# find their tips with find_outlets; the phantom families of real anatomy
# (workflows/phantom_families.h) in anatomy_test.
target_link_libraries(outlets_capping_tests PRIVATE arbor::phantoms arbor::surface arbor::outlets arbor::workflows)
target_compile_definitions(outlets_capping_tests PRIVATE ARBOR_CAPPING_PHANTOM_TESTS=1)
target_sources(outlets_capping_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/anatomy_test.cpp
                                             ${CMAKE_CURRENT_LIST_DIR}/real_coarse_test.cpp
                                             ${CMAKE_CURRENT_LIST_DIR}/vessel_loops_test.cpp
                                             ${CMAKE_CURRENT_LIST_DIR}/aneurysm_test.cpp)
