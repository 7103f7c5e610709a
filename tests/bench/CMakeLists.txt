# The benchmark programs' shared option parsing (bench/bench_options.h, header only).
arbor_add_test_runner(bench_tests SOURCES bench_options_test.cpp LIBS arbor::core)
