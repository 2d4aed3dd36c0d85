# Regression tests of the Pipeline CLIs on a small HeadPhantom cohort at 1.5 mm (MakePipelineCohort.cmake):
# FitCraniofacialCohort (fit, failure report, model, reuse, interrupted run, bad inputs, Slicer invocation) and
# ReconstructFace's raw paths (CT, raw skull surfaces) with the model FitCraniofacialCohort built.
if(NOT TARGET FitCraniofacialCohort OR NOT TARGET HeadPhantom OR NOT TARGET ReconstructFace OR NOT BUILD_TESTING)
  return()
endif()
set(_tmp ${PROJECT_BINARY_DIR}/Testing/Temporary/PipelineCLI)
set(_templates ${PROJECT_BINARY_DIR}/share/CranioFace/templates)

add_test(NAME PipelineCLI.Cohort
  COMMAND ${CMAKE_COMMAND} -DPHANTOM=$<TARGET_FILE:HeadPhantom> -DOUTPUT=${_tmp}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/MakePipelineCohort.cmake)
# Fixture chain (cf_add_gtest takes one value per property): PhantomTemplates -> PipelineCohort -> PipelineFittedCohort.
cf_test_timeout(_cf_timeout 300)
set_tests_properties(PipelineCLI.Cohort PROPERTIES FIXTURES_SETUP PipelineCohort FIXTURES_REQUIRED PhantomTemplates
  ENVIRONMENT "CRANIOFACE_PHANTOM_CACHE_DIR=${PROJECT_BINARY_DIR}/Testing/Temporary/phantom-cache" TIMEOUT ${_cf_timeout})

# As Slicer runs it: one listed subject into a kept folder (a repeated ctest run reuses it).
cf_add_slicer_cli_invocation_test(FitCraniofacialCohort SlicerRun
  ARGS outputDirectory=${_tmp}/slicer inputList=${_tmp}/slicer.txt templateDirectory=${_templates}
    skinThreshold=-400 threads=1)
set_tests_properties(FitCraniofacialCohort.SlicerRun PROPERTIES FIXTURES_REQUIRED "PipelineCohort;PhantomTemplates")

set(_defs CF_PIPELINE_DATA="${_tmp}" CF_TEMPLATES="${_templates}"
  CF_FIT_COHORT_CLI="$<TARGET_FILE:FitCraniofacialCohort>" CF_RECONSTRUCT_CLI="$<TARGET_FILE:ReconstructFace>")
# The fitting tests also set up the fixture PipelineFittedCohort: their model of the fitted cohort.
cf_add_gtest(Pipeline cfFitCraniofacialCohortCLIGTests SOURCES cfFitCraniofacialCohortCLIGTest.cxx
  LIBRARIES nlohmann_json::nlohmann_json CranioFaceTestSupport
  PROPERTIES FIXTURES_REQUIRED PipelineCohort FIXTURES_SETUP PipelineFittedCohort LABELS CLI)
cf_add_gtest(Pipeline cfReconstructFaceCLIGTests SOURCES cfReconstructFaceCLIGTest.cxx
  LIBRARIES nlohmann_json::nlohmann_json CranioFaceTestSupport
  PROPERTIES FIXTURES_REQUIRED PipelineFittedCohort LABELS CLI)
foreach(_t cfFitCraniofacialCohortCLIGTests cfReconstructFaceCLIGTests)
  target_compile_definitions(${_t} PRIVATE ${_defs})
  add_dependencies(${_t} FitCraniofacialCohort ReconstructFace HeadPhantom)
endforeach()
