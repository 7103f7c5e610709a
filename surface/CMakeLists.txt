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
  PRIVATE arbor::checks VTK::CommonExecutionModel VTK::FiltersCore VTK::IOGeometry VTK::IOLegacy VTK::IOXML)
target_compile_options(arbor_surface PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS arbor_surface MODULES ${VTK_LIBRARIES})
