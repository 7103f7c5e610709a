# Read by ctest (TEST_INCLUDE_FILES of every test folder, tests/CMakeLists.txt, which also
# reads the names at configure time so these tests never get "unit"): the tests that read
# the shared real data (ARBOR_DATA_DIR/vmtk-aorta; they skip when it is absent) get the
# label "real-data" (added to "slow" where slow_tests.cmake lists them too). Names a folder
# does not hold are ignored.
set_tests_properties(
  segmentation_tests.ImageIo.RealAortaGeometry
  segmentation_tests.Segment.RealAortaLevelSet
  outlets_tests.AortaOutlets.ThreeTipsAtTheOpenings
  outlets_capping_tests.OpenEnds.SharedOpenEndedAortaGivesItsThreeOutlets
  outlets_capping_tests.RealCoarse.DecimatedAortaKeepsItsThreeOutlets
  workflow_tests.Workflow.RealAortaLevelSetGivesInletAndTwoOutlets
  workflow_tests.Workflow.RealAortaCtWholeArterialTreeMeshes
  workflow_tests.Workflow.RealAortaCtWithDefaultsSizesTheAortaByItsRadius
  cli_tests.Cli.OpenEndedSurfaceBecomesOutletsAndAMesh
  PROPERTIES LABELS real-data)
