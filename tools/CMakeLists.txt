# Developer tools (not part of the pipeline): a PNG renderer for looking at surfaces.
find_package(VTK 9.1 COMPONENTS CommonCore CommonDataModel IOXML IOGeometry IOImage
             RenderingCore RenderingOpenGL2 InteractionStyle QUIET)
if(VTK_FOUND)
  add_executable(render_surface render_surface.cpp)
  target_link_libraries(render_surface PRIVATE ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS render_surface MODULES ${VTK_LIBRARIES})
endif()
