# The I/O tests write VTP files with VTK directly (non-default label types, NaN points).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
set(ARBOR_SURFACE_TEST_SOURCES mesh_io_test.cpp extract_test.cpp smooth_test.cpp undo_crossings_test.cpp)
# undo_crossings_test hands the guarded surface to TetGen (arbor::volume).
set(ARBOR_SURFACE_TEST_LIBS arbor::surface arbor::checks arbor::volume arbor::core VTK::IOXML OpenMP::OpenMP_CXX)
# Phantom-tree extraction (arbor::phantoms); decimation of the coarse phantom family
# (workflows/phantom_families.h).
list(APPEND ARBOR_SURFACE_TEST_SOURCES phantom_extract_test.cpp decimate_test.cpp)
list(APPEND ARBOR_SURFACE_TEST_LIBS arbor::phantoms arbor::workflows)
arbor_add_test_runner(surface_tests
  SOURCES ${ARBOR_SURFACE_TEST_SOURCES}
  LIBS ${ARBOR_SURFACE_TEST_LIBS})
vtk_module_autoinit(TARGETS surface_tests MODULES VTK::IOXML)
