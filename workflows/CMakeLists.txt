# arbor::workflows: phantom generator, YAML workflows, stage runner; arbormesh executable.
set(ARBOR_WORKFLOW_SOURCES)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/phantom.cpp")
  list(APPEND ARBOR_WORKFLOW_SOURCES phantom.cpp)
endif()
add_library(arbor_workflows STATIC ${ARBOR_WORKFLOW_SOURCES} version.cpp)
add_library(arbor::workflows ALIAS arbor_workflows)
target_link_libraries(arbor_workflows PUBLIC arbor::core nlohmann_json::nlohmann_json)
target_compile_definitions(arbor_workflows PRIVATE ARBOR_VERSION="${PROJECT_VERSION}")

add_executable(arbormesh main.cpp)
target_link_libraries(arbormesh PRIVATE arbor::workflows)
foreach(lib segmentation surface outlets volume)
  if(TARGET arbor::${lib})
    target_link_libraries(arbormesh PRIVATE arbor::${lib})
  endif()
endforeach()
# The executable sits at the top of the build tree: build/arbormesh.
set_target_properties(arbormesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
