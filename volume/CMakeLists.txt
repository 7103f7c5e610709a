# arbor::volume: TetGen tetrahedralization of a capped, labelled surface, quality figures,
# and the volume-mesh writers (VTU, Gmsh 4.1, SimVascular mesh-complete).
# TetGen, VTK and CGAL stay private: no public header names their types.
find_package(TetGen 1.5 REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

add_library(arbor_volume STATIC
  internal/tetgen_terminate.cpp
  internal/vtk_xml.cpp
  boundary_slivers.cpp
  mesh_volume.cpp
  quality.cpp
  remesh.cpp
  sizing.cpp
  sliver.cpp
  surface_names.cpp
  tet_mesh.cpp
  tetrahedralize.cpp
  volume_formats.cpp
  write_gmsh.cpp
  write_openfoam.cpp
  write_simvascular.cpp
  write_vtu.cpp)
add_library(arbor::volume ALIAS arbor_volume)
target_include_directories(arbor_volume PUBLIC ${ARBOR_SOURCE_ROOT})
target_link_libraries(arbor_volume
  PUBLIC arbor::core nlohmann_json::nlohmann_json
  PRIVATE arbor::checks TetGen::TetGen CGAL::CGAL OpenMP::OpenMP_CXX VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_options(arbor_volume PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS arbor_volume MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
