# arbor::surface: surface I/O, TriMesh <-> vtkPolyData, mask -> closed surface (flying edges),
# volume-conserving smoothing.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore
  CommonDataModel
  CommonExecutionModel
  FiltersCore
  IOGeometry
  IOLegacy
  IOXML)

add_library(arbor_surface STATIC
  decimate.cpp
  extract.cpp
  frame.cpp
  mesh_io.cpp
  ply_io.cpp
  smooth.cpp
  undo_crossings.cpp
  vtk_convert.cpp)
add_library(arbor::surface ALIAS arbor_surface)
target_include_directories(arbor_surface PUBLIC ${ARBOR_SOURCE_ROOT})
# vtk_convert.h names vtkPolyData / vtkSmartPointer, so those two modules are public;
# readers, writers and filters stay private.
target_link_libraries(arbor_surface
  PUBLIC arbor::core VTK::CommonCore VTK::CommonDataModel
  PRIVATE arbor::checks OpenMP::OpenMP_CXX VTK::CommonExecutionModel VTK::FiltersCore VTK::IOGeometry
          VTK::IOLegacy VTK::IOXML)
target_compile_options(arbor_surface PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS arbor_surface MODULES ${VTK_LIBRARIES})

# arbor::render: PNG pictures of a surface (VTK offscreen through GLX) and the headless
# driver that draws them in a child process on $DISPLAY or a private Xvfb. Separate from
# arbor::surface so only what makes pictures links OpenGL.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOImage RenderingCore
             RenderingFreeType RenderingOpenGL2 InteractionStyle)
add_library(arbor_render STATIC render.cpp headless_render.cpp)
add_library(arbor::render ALIAS arbor_render)
target_include_directories(arbor_render PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_render
  PUBLIC arbor::core VTK::CommonCore VTK::CommonDataModel
  PRIVATE VTK::IOImage VTK::RenderingCore VTK::RenderingFreeType VTK::RenderingOpenGL2
          VTK::InteractionStyle)
target_compile_options(arbor_render PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS arbor_render
  MODULES VTK::RenderingCore VTK::RenderingFreeType VTK::RenderingOpenGL2 VTK::InteractionStyle)
