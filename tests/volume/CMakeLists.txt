find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
arbor_add_test_runner(volume_tests
  SOURCES tetrahedralize_test.cpp quality_test.cpp write_vtu_test.cpp write_gmsh_test.cpp
          write_simvascular_test.cpp volume_formats_test.cpp self_intersection_test.cpp
          sizing_remesh_test.cpp write_openfoam_test.cpp frame_test.cpp boundary_slivers_test.cpp
          sliver_test.cpp
  LIBS arbor::volume arbor::checks arbor::outlets_capping arbor::phantoms arbor::workflows arbor::core OpenMP::OpenMP_CXX VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

# The solver tools' own checks (OpenFOAM checkMesh and gmshToFoam, dolfinx with gmsh) on
# two cases meshed once by a CTest fixture: the demo and a 108-outlet phantom. The tools
# come from Debian (scripts/install-deps.sh, "solver tools" group); a missing tool makes
# these tests FAIL with the package to install, never skip.
set(ARBOR_SOLVER_CASES "${CMAKE_CURRENT_BINARY_DIR}/tmp/solver-cases")
add_test(NAME volume_solver_cases
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/make_solver_cases.sh" "$<TARGET_FILE:arbormesh>"
                 "${ARBOR_SOLVER_CASES}")
# Labelled "slow" here, as are the checks below: slow_tests.cmake is read before this
# folder's add_test lines and the checks' discovery, and names parameterized tests without
# the " # GetParam() = ..." that ctest's names carry.
set_tests_properties(volume_solver_cases PROPERTIES FIXTURES_SETUP solver_cases TIMEOUT 1800 LABELS slow)
add_executable(volume_solver_tests solver_tools_test.cpp)
target_link_libraries(volume_solver_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(volume_solver_tests PRIVATE
  ARBOR_SOLVER_CASES="${ARBOR_SOLVER_CASES}"
  ARBOR_DOLFINX_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/dolfinx_facet_areas.py")
gtest_discover_tests(volume_solver_tests TEST_PREFIX "volume_solver_tests." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED solver_cases LABELS slow)
