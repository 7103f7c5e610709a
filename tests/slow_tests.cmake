# Read by ctest (TEST_INCLUDE_FILES of every test folder, tests/CMakeLists.txt, which also
# reads the names at configure time so these tests never get "unit"): the slowest
# tests get the label "slow". scripts/test.sh runs them once, in the normal (Release) build,
# and leaves them out of the sanitizer build (ctest -LE slow), where they would take 3-10x
# as long. Names a folder does not hold are ignored. Chosen from the Release timings of
# the whole suite (ctest's CTestCostData): every test above about 4.5 s; the smaller runs of
# the same code paths (Y and trifurcation trees, capsules, the CLI bad-input table) stay in
# the sanitizer run.
set_tests_properties(
  volume_tests.TetrahedralizePhantom.TreeWithFiftyOutlets
  volume_tests.TetrahedralizePhantom.YBifurcation
  volume_tests.TetrahedralizeFailure.NonConvergingRefinementIsStageError
  volume_tests.Tetrahedralize.CappedCylinderWithBoundarySplitting
  outlets_tests.TreeOutlets.PhantomTreeSensitivityAndPrecision
  outlets_capping_tests.CappingTree.SmoothedHundredTips
  outlets_capping_tests.CappingTree.RawStaircaseHundredTips
  outlets_capping_tests.TruncateAndCap.ThousandsOfCutsOnTwoMillionTriangles
  cli_tests.Cli.DemoProducesMaskAndClosedSmoothedSurface
  cli_tests.Cli.OutletsOnItsOwnOutputFindsTheSameOutlets
  cli_tests.Cli.PhantomSegmentSurfaceChain
  workflow_tests.Workflow.NoisyImageToLabelledVolumeMesh
  workflow_tests.Workflow.DicomSeriesFolderToLabelledVolumeMesh
  workflow_tests.Workflow.CoarseDecimatedTreeMeshesToSolverQuality
  workflow_tests.Workflow.RemeshThatCrossesKeepsTheGivenWallOnlyThere
  outlets_capping_tests.AnatomyFamilies.ExtremelyCoarseBandsCrossNoNearbyWall
  workflow_tests.Workflow.RealAortaLevelSetGivesInletAndTwoOutlets
  surface_tests.PhantomExtract.TreeOfAboutThirtyTipsIsClosedOutwardAndKeepsItsVolume
  # Trees of a thousand tips, the anatomy families, the real CT, the solver cases, cohorts.
  outlets_capping_tests.CappingTree.SmoothedThousandTips
  outlets_capping_tests.CappingTree.RawStaircaseThousandTips
  outlets_capping_tests.AnatomyFamilies.ShortStubs
  outlets_capping_tests.AnatomyFamilies.FlatFlaredAndBulbousEnds
  outlets_capping_tests.AnatomyFamilies.ThinRidgedVesselsFromNoisyLabels
  outlets_capping_tests.AnatomyFamilies.ThinRidgedRawOrLaplacianSmoothedAreSearchedOnASmoothedCopy
  outlets_capping_tests.AnatomyFamilies.ThinRidgedSmoothedAsSlicerDoesIsCutWithoutAborting
  outlets_capping_tests.AnatomyFamilies.CoarseDecimatedTubes
  outlets_capping_tests.AnatomyFamilies.DecimatedTrunksKeepTheirInlet
  outlets_capping_tests.AnatomyFamilies.ExtremelyCoarseDecimatedTubes
  outlets_capping_tests.AnatomyFamilies.OpenEndsAreCutAndCapped
  outlets_capping_tests.AnatomyFamilies.VesselsLeavingTheFieldOfView
  outlets_capping_tests.AnatomyFamilies.UnitsDoNotMatter
  outlets_capping_tests.AnatomyFamilies.UnitsDoNotMatterOnADecimatedTree
  outlets_capping_tests.VesselLoops.BridgesBetweenBranchesAddNoOutletAndLoseNone
  outlets_capping_tests.Aneurysms.DomesOnAVesselsSideAreWall
  workflow_tests.Workflow.RealAortaCtWholeArterialTreeMeshes
  workflow_tests.Workflow.RealAortaCtWithDefaultsSizesTheAortaByItsRadius
  cli_tests.Cli.OpenEndedSurfaceBecomesOutletsAndAMesh
  volume_solver_cases
  volume_solver_tests.SolverCases.PhantomHasAtLeastAHundredOutlets
  volume_solver_tests.Cases/SolverCase.CheckMeshOnTheOpenFoamCase/demo
  volume_solver_tests.Cases/SolverCase.CheckMeshOnTheOpenFoamCase/p108
  volume_solver_tests.Cases/SolverCase.QualityBars/demo
  volume_solver_tests.Cases/SolverCase.QualityBars/p108
  volume_solver_tests.Cases/MshCase.GmshToFoamOfMeshMshThenCheckMesh/demo
  volume_solver_tests.Cases/MshCase.DolfinxReadsMeshMshFacetAreasEqualCapAreas/demo
  cohort_tests.Cohort.ThreePhantomsOfDifferentShapesGiveTheirTruthAndARerunDoesNothing
  cohort_tests.Cohort.AFailingScanIsAFailedRowTheOthersAreOkAndSnakemakeExitsZero
  slurm_tests.Slurm.TestScriptExitsZeroAndLeavesNoDaemonRunning
  PROPERTIES LABELS slow)
