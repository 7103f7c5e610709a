# arbor::workflows: stage functions, YAML workflows and the runner, the phantom families
# (phantoms made into surfaces as real anatomy looks);
# the arbormesh executable (a thin CLI over the same config structs).
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
add_library(arbor_workflows STATIC cli.cpp config.cpp dihedral_histogram.cpp image_border.cpp parameters.cpp phantom_families.cpp
            report_html.cpp runner.cpp stages.cpp version.cpp)
add_library(arbor::workflows ALIAS arbor_workflows)
target_link_libraries(arbor_workflows
  PUBLIC arbor::core arbor::segmentation arbor::surface arbor::outlets arbor::outlets_capping
         arbor::volume arbor::phantoms nlohmann_json::nlohmann_json
  PRIVATE arbor::checks yaml-cpp CLI11::CLI11 OpenMP::OpenMP_CXX arbor::render VTK::IOXML)
target_compile_definitions(arbor_workflows PRIVATE ARBOR_VERSION="${PROJECT_VERSION}")
target_compile_options(arbor_workflows PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS arbor_workflows MODULES VTK::IOXML)

add_executable(arbormesh main.cpp)
target_link_libraries(arbormesh PRIVATE arbor::workflows arbor::huge_page_new)
# The executable sits at the top of the build tree: build/arbormesh.
set_target_properties(arbormesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
