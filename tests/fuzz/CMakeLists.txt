# libFuzzer targets (ARBOR_FUZZ=ON with clang; scripts/fuzz.sh builds them in build-fuzz/
# and runs each on its seed corpus in corpus/<target>/). The libraries are instrumented
# by the top-level ARBOR_FUZZ flags; the programs add libFuzzer's main here.
function(arbor_add_fuzzer name source)
  cmake_parse_arguments(F "" "EXT" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  if(F_EXT)
    target_compile_definitions(${name} PRIVATE ARBOR_FUZZ_EXT="${F_EXT}")
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND ARBOR_FUZZERS ${name})
  set(ARBOR_FUZZERS ${ARBOR_FUZZERS} PARENT_SCOPE)
endfunction()

find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore IOXML IOLegacy IOGeometry)
foreach(fmt stl vtp vtk obj ply)
  arbor_add_fuzzer(fuzz_${fmt} surface_reader_fuzz.cpp EXT ".${fmt}" LIBS arbor::surface arbor::core)
  vtk_module_autoinit(TARGETS fuzz_${fmt} MODULES VTK::IOXML VTK::IOLegacy VTK::IOGeometry)
endforeach()
# Debian's ITK headers refuse clang; see itk_clang_shim.h.
target_compile_options(arbor_segmentation PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/itk_clang_shim.h)
foreach(fmt nii nrrd mha)
  arbor_add_fuzzer(fuzz_${fmt} image_reader_fuzz.cpp EXT ".${fmt}" LIBS arbor::segmentation arbor::core)
endforeach()
# Undefined behaviour outside this module's reach (the top CMakeLists.txt says which):
# ITK's neighbourhood iterator offsets a null pointer.
target_compile_options(arbor_segmentation PRIVATE -fno-sanitize=pointer-overflow)
find_package(yaml-cpp REQUIRED)
arbor_add_fuzzer(fuzz_workflow workflow_fuzz.cpp LIBS arbor::workflows)
arbor_add_fuzzer(fuzz_outlets outlets_fuzz.cpp
  LIBS arbor::outlets arbor::outlets_capping arbor::workflows arbor::surface arbor::core OpenMP::OpenMP_CXX)

add_custom_target(fuzzers DEPENDS ${ARBOR_FUZZERS})
