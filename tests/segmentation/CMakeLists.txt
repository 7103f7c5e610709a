arbor_add_test_runner(segmentation_tests
  SOURCES image_io_test.cpp segment_test.cpp
  LIBS arbor::segmentation)
