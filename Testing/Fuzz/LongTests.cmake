# Read by ctest (TEST_INCLUDE_FILES of Testing/Fuzz, the last folder: every other test is defined by then): the tests
# that take more than 10 s in a Release build get the label Long, so that CI's sanitizer run, 2-5 times slower, can
# leave them out (ctest -LE Long); `./cranioface sanitize` runs them. Names absent from a build are ignored.
# From build/Testing/Temporary/CTestCostData.txt (third column: seconds); regenerate the lists after a full run with
#   awk 'NF==3 && $3>10 {print $1}' build/Testing/Temporary/CTestCostData.txt | sort
# set_tests_properties replaces the labels: the Slicer CLI tests keep theirs here.
set(_cf_long_slicer_tests BuildCraniofacialTemplates.SlicerRun)
set(_cf_long_tests
  RealCT.HeadsqUserPath
  Pipeline.BuildCraniofacialTemplatesCLI.TemplatesFromAPhantomCTFitOtherSubjectsInCorrespondence
  Pipeline.BuildCraniofacialTemplatesCLI.TemplatesFromAPhantomSubjectsMeshes
  Pipeline.CraniofacialSurfacesFittingFilter.PassesFittedMeshesThroughAndFitsRawSurfaces
  Pipeline.CraniofacialTemplateBuilder.BuildsTemplatesFromAPhantomSubjectsSurfaces
  Pipeline.CraniofacialTemplateBuilder.TemplatesOfOneSubjectFitAnotherInCorrespondence
  Pipeline.CraniofacialTemplateBuilder.UpdatesLazily
  Pipeline.CraniofacialTemplateBuilder.WritesAFolderThatReadsBackAndRefusesANonEmptyOne
  Pipeline.CraniofacialTemplateFittingFilter.FitsAPhantomCTWithinTheTargetsAndUpdatesLazily
  Pipeline.CraniofacialTemplateFittingFilter.SameFitInAnyScannerFrame
  Pipeline.CraniofacialTemplateFittingFilter.SaysSoWhenTheScanHoldsNoSkullOrNoJaw
  Pipeline.FitCraniofacialCohortCLI.FitsReportsFailuresBuildsTheModelReusesAndResumes
  Pipeline.FitCraniofacialCohortCLI.ScansThatAreNotAHeadCTAreListedAsFailures
  Pipeline.HeadsqPose.ReconstructFaceRunsInAnyScannerFrame
  Pipeline.ReconstructFaceCLI.PredictsTheFaceFromACTOrRawSkullSurfaces
  Pipeline.ReconstructFaceCLI.ScansThatAreNotAHeadCTAreOneLineErrors
  Pipeline.TemplateBoneSplitFilter.FittingPipelineFitsAClosedBite
  Pipeline.TemplateBoneSplitFilter.LeavesTheVertebraeOutOfTheMandible
  Pipeline.TemplateBoneSplitFilter.SplitsClosedJawsAsTheTruthDoes
  Registration.MeshToMeshRegistrationFilter.OuterTemplateStaysOnTheOuterShellOfATwoShellSubject
  Surface.TemplateResolutionRemeshFilter.KeepsAThinShellManifold
  Surface.TemplateResolutionRemeshFilter.RefinesACoarseSurfaceUpToTheTarget
  Surface.TemplateResolutionRemeshFilter.RemeshesAStaircaseIsoSurfaceToTemplateResolution
)
set_tests_properties(${_cf_long_tests} PROPERTIES LABELS Long)
set_tests_properties(${_cf_long_slicer_tests} PROPERTIES LABELS "CLI;SlicerCLI;Long")
