arbor_add_test_runner(outlets_tests
  SOURCES curvature_test.cpp aicc_test.cpp grow_tip_test.cpp cut_plane_test.cpp find_outlets_test.cpp
  LIBS arbor::outlets arbor::core)
