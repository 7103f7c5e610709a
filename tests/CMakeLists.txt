# One GoogleTest runner per module (DESIGN.md §1). Each folder adds its own.
function(arbor_add_test_runner name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main arbor::huge_page_new)
  target_compile_definitions(${name} PRIVATE
    ARBOR_DATA_DIR="${ARBOR_DATA_DIR}"
    ARBOR_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    ARBORMESH_EXE="$<TARGET_FILE_DIR:arbormesh>/arbormesh")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # Label the slow tests (listed in slow_tests.cmake) once the discovered tests exist: the
  # file is read by ctest after this runner's discovery include (CTest ignores names that
  # are not in the directory).
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${ARBOR_SOURCE_ROOT}/tests/slow_tests.cmake)
endfunction()

foreach(module core segmentation surface outlets volume workflows)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
