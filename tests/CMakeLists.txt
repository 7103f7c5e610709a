# One GoogleTest runner per module (DESIGN.md §1). Each folder adds its own.
# Labels (ctest -L / -LE): "unit" on the fast in-process tests of each runner, "slow" on
# those listed in slow_tests.cmake, "real-data" on those listed in real_data_tests.cmake
# (they read the shared data and skip without it). A listed test is discovered apart, with
# a gtest filter, so that it never gets "unit"; the END_TO_END runners (they run the
# arbormesh executable or whole workflows) get no "unit". `ctest -L unit` runs the fast ones.
set(ARBOR_LABEL_LISTS ${CMAKE_CURRENT_SOURCE_DIR}/slow_tests.cmake ${CMAKE_CURRENT_SOURCE_DIR}/real_data_tests.cmake)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARBOR_LABEL_LISTS})
set(ARBOR_LABELLED_TESTS "")
foreach(list_file ${ARBOR_LABEL_LISTS})
  file(STRINGS ${list_file} lines REGEX "^  [A-Za-z0-9_]+\\.[^ ]+$")
  foreach(line ${lines})
    string(STRIP "${line}" line)
    list(APPEND ARBOR_LABELLED_TESTS "${line}")
  endforeach()
endforeach()

function(arbor_add_test_runner name)
  cmake_parse_arguments(T "END_TO_END" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main arbor::huge_page_new)
  target_compile_definitions(${name} PRIVATE
    ARBOR_DATA_DIR="${ARBOR_DATA_DIR}"
    ARBOR_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    ARBORMESH_EXE="$<TARGET_FILE_DIR:arbormesh>/arbormesh")
  # This runner's listed tests, as a gtest filter ("Suite.Name:Suite.Other").
  set(listed "")
  foreach(t ${ARBOR_LABELLED_TESTS})
    string(FIND "${t}" "${name}." at)
    if(at EQUAL 0)
      string(LENGTH "${name}." skip)
      string(SUBSTRING "${t}" ${skip} -1 gtest_name)
      list(APPEND listed "${gtest_name}")
    endif()
  endforeach()
  list(JOIN listed ":" listed)
  set(discover ${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60)
  if(T_END_TO_END)
    gtest_discover_tests(${discover} PROPERTIES TIMEOUT 600)
  elseif(listed STREQUAL "")
    gtest_discover_tests(${discover} PROPERTIES TIMEOUT 600 LABELS unit)
  else()
    gtest_discover_tests(${discover} TEST_FILTER "-${listed}" PROPERTIES TIMEOUT 600 LABELS unit)
    gtest_discover_tests(${discover} TEST_FILTER "${listed}" PROPERTIES TIMEOUT 600)
  endif()
  # Label the listed tests once the discovered tests exist: the files are read by ctest
  # after this runner's discovery includes (CTest ignores names that are not in the directory).
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${ARBOR_LABEL_LISTS})
endfunction()

# The sources agree with .clang-format (clang-format 14 from install-deps.sh).
add_test(NAME SourceFormat COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(SourceFormat PROPERTIES LABELS unit TIMEOUT 300)

foreach(module core segmentation surface outlets volume phantoms workflows bench)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
