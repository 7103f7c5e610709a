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
add_subdirectory(workflows)

if(ARBOR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(ARBOR_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(ARBOR_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
