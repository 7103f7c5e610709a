arbor_add_test_runner(core_tests
  SOURCES topology_test.cpp geometry_test.cpp atomic_file_test.cpp isolate_test.cpp
  LIBS arbor::core)
