arbor_add_test_runner(phantom_tests SOURCES phantom_test.cpp LIBS arbor::workflows arbor::segmentation)
arbor_add_test_runner(config_tests SOURCES config_test.cpp LIBS arbor::workflows)
arbor_add_test_runner(workflow_tests SOURCES workflow_test.cpp LIBS arbor::workflows)
arbor_add_test_runner(cli_tests SOURCES cli_test.cpp LIBS arbor::workflows)
add_dependencies(cli_tests arbormesh)
# One test per bad input at the CLI (docs/errors.md): runs the arbormesh executable.
arbor_add_test_runner(bad_input_tests SOURCES bad_input_test.cpp LIBS arbor::workflows)
add_dependencies(bad_input_tests arbormesh)
# The inputs the fuzzers found (tests/fuzz/regressions/), through their targets' code paths.
arbor_add_test_runner(fuzz_regression_tests SOURCES fuzz_regression_test.cpp LIBS arbor::workflows)
target_compile_definitions(fuzz_regression_tests PRIVATE ARBOR_FUZZ_REGRESSIONS="${ARBOR_SOURCE_ROOT}/tests/fuzz/regressions")
