arbor_add_test_runner(surface_tests
  SOURCES extract_test.cpp
  LIBS arbor::surface arbor::core)
