# The phantom families (workflows/phantom_families.h); the generator's own tests are in tests/phantoms.
arbor_add_test_runner(phantom_families_tests SOURCES phantom_families_test.cpp LIBS arbor::workflows)
# Faces on the image border (workflows/image_border.h), opened and made outlets.
arbor_add_test_runner(image_border_tests SOURCES image_border_test.cpp LIBS arbor::workflows)
arbor_add_test_runner(config_tests SOURCES config_test.cpp LIBS arbor::workflows)
# The parameter registry through YAML, CLI, helps and report (workflows/parameters.h).
arbor_add_test_runner(parameters_tests SOURCES parameters_test.cpp LIBS arbor::workflows)
arbor_add_test_runner(workflow_tests END_TO_END SOURCES workflow_test.cpp LIBS arbor::workflows)
arbor_add_test_runner(cli_tests END_TO_END SOURCES cli_test.cpp phantom_cli_test.cpp LIBS arbor::workflows)
add_dependencies(cli_tests arbormesh)

# Cohorts through snakemake (and Slurm), report.html. The snakemake tests run the
# arbormesh under test from PATH and read the Snakefile from the source tree.
find_package(VTK 9.1 REQUIRED COMPONENTS IOImage)
arbor_add_test_runner(cohort_tests END_TO_END SOURCES cohort_test.cpp LIBS arbor::workflows arbor::segmentation)
target_compile_definitions(cohort_tests PRIVATE ARBOR_SOURCE_DIR="${ARBOR_SOURCE_ROOT}")
add_dependencies(cohort_tests arbormesh)
arbor_add_test_runner(slurm_tests END_TO_END SOURCES slurm_test.cpp LIBS)
target_compile_definitions(slurm_tests PRIVATE ARBOR_SOURCE_DIR="${ARBOR_SOURCE_ROOT}")
add_dependencies(slurm_tests arbormesh)
arbor_add_test_runner(report_html_tests SOURCES report_html_test.cpp LIBS arbor::workflows arbor::render VTK::IOImage)
vtk_module_autoinit(TARGETS report_html_tests MODULES VTK::IOImage)
# One test per bad input at the CLI (docs/errors.md): runs the arbormesh executable.
arbor_add_test_runner(bad_input_tests END_TO_END SOURCES bad_input_test.cpp LIBS arbor::workflows)
add_dependencies(bad_input_tests arbormesh)
# The inputs the fuzzers found (tests/fuzz/regressions/), through their targets' code paths.
arbor_add_test_runner(fuzz_regression_tests SOURCES fuzz_regression_test.cpp LIBS arbor::workflows)
target_compile_definitions(fuzz_regression_tests PRIVATE ARBOR_FUZZ_REGRESSIONS="${ARBOR_SOURCE_ROOT}/tests/fuzz/regressions")
