# Tests of truncation, capping and outlet labelling; included from tests/CMakeLists.txt.
arbor_add_test_runner(outlets_capping_tests
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/truncate_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/cap_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/label_outlets_test.cpp
  LIBS arbor::outlets_capping arbor::core)
