# Developer tools (not part of the pipeline): a PNG renderer for looking at surfaces.
find_package(VTK 9.1 COMPONENTS CommonCore CommonDataModel IOXML IOGeometry QUIET)
if(VTK_FOUND)
  add_executable(render_surface render_surface.cpp)
  target_link_libraries(render_surface PRIVATE arbor::render VTK::IOXML VTK::IOGeometry)
  vtk_module_autoinit(TARGETS render_surface MODULES VTK::IOXML VTK::IOGeometry)
endif()
add_executable(check_surface check_surface.cpp)
target_link_libraries(check_surface PRIVATE arbor::surface arbor::checks arbor::core)
