cmake_minimum_required(VERSION 3.18)
project(arbormesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(ARBOR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARBOR_BUILD_BENCH "Build the benchmark programs" ON)
option(ARBOR_BUILD_TOOLS "Build developer tools (tools/render_surface)" ON)
# Sanitizer build of the whole tree (scripts/test.sh builds build-asan/ with
# "address,undefined"); undefined behaviour aborts instead of printing and going on.
set(ARBOR_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
# libFuzzer targets in tests/fuzz/ (clang only; scripts/fuzz.sh builds them in build-fuzz/).
option(ARBOR_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, ASan + UBSan)" OFF)
if(ARBOR_SANITIZE OR ARBOR_FUZZ)
  # ASan's allocator must see every operator new: no replacement (core/huge_page_new.cpp).
  set(ARBOR_HUGE_PAGE_NEW_DEFAULT OFF)
else()
  set(ARBOR_HUGE_PAGE_NEW_DEFAULT ON)
endif()
option(ARBOR_HUGE_PAGE_NEW "Link core/huge_page_new.cpp (transparent huge pages) into the programs"
       ${ARBOR_HUGE_PAGE_NEW_DEFAULT})
if(ARBOR_SANITIZE)
  add_compile_options(-fsanitize=${ARBOR_SANITIZE} -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ARBOR_SANITIZE} -fno-sanitize-recover=undefined)
endif()
if(ARBOR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ARBOR_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Every library is instrumented for coverage and the sanitizers; the fuzz programs add
  # libFuzzer's main (-fsanitize=fuzzer) at link time (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CGAL REQUIRED)  # capping, self-intersection checks, the skeleton benchmark

# Sources include headers by module path: #include "core/tri_mesh.h".
set(ARBOR_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")
set(ARBOR_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real data used by tests that skip when it is absent")

add_subdirectory(core)
add_subdirectory(checks)
add_subdirectory(segmentation)
add_subdirectory(surface)
add_subdirectory(outlets)
add_subdirectory(volume)
add_subdirectory(phantoms)
add_subdirectory(workflows)

if(ARBOR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
# Undefined behaviour the sanitizer builds found in code that is not this module's to fix,
# each check turned off for the one library where it fires (see also tests/fuzz/CMakeLists.txt):
#  - ITK 5.2's ConstNeighborhoodIterator (a header template instantiated in segment.cpp)
#    adds an offset to a null pointer ("applying non-zero offset ... to null pointer").
if(ARBOR_SANITIZE)
  target_compile_options(arbor_segmentation PRIVATE -fno-sanitize=pointer-overflow)
endif()
if(ARBOR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ARBOR_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(ARBOR_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
