arbor_add_test_runner(phantom_tests SOURCES phantom_test.cpp LIBS arbor::workflows arbor::segmentation)
