find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
arbor_add_test_runner(volume_tests
  SOURCES tetrahedralize_test.cpp quality_test.cpp write_vtu_test.cpp write_gmsh_test.cpp
          write_simvascular_test.cpp volume_formats_test.cpp self_intersection_test.cpp
  LIBS arbor::volume arbor::checks arbor::outlets_capping arbor::workflows arbor::core VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
