# The phantom generator (phantoms/): trees, ends, rasterisers, label noise, open ends, fields of
# view, scoring. The tests segment and extract the phantoms' images (ITK, VTK) and build
# family surfaces (workflows/phantom_families.h) to check them.
arbor_add_test_runner(phantom_tests
  SOURCES phantom_test.cpp phantom_ends_test.cpp phantom_label_noise_test.cpp phantom_open_ends_test.cpp
    phantom_fov_test.cpp phantom_score_test.cpp
  LIBS arbor::phantoms arbor::workflows arbor::segmentation arbor::surface)
