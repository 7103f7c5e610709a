# The I/O tests write VTP files with VTK directly (non-default label types, NaN points).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
arbor_add_test_runner(surface_tests
  SOURCES mesh_io_test.cpp extract_test.cpp smooth_test.cpp
  LIBS arbor::surface arbor::core VTK::IOXML)
vtk_module_autoinit(TARGETS surface_tests MODULES VTK::IOXML)
