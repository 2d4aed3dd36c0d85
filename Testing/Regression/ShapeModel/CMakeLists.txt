# Regression tests of the ShapeModel CLIs (BuildCraniofacialModel, ReconstructFace, EvaluateCraniofacialModel)
# on a small synthetic cohort (cfMakeSyntheticCraniofacialCohort: 8 subjects drawn from a known linear model),
# run the way 3D Slicer runs them, plus bad inputs.
if(NOT TARGET CranioFacePrediction OR NOT TARGET BuildCraniofacialModel)
  return()
endif()
add_executable(cfMakeSyntheticCraniofacialCohort cfMakeSyntheticCraniofacialCohort.cxx)
target_link_libraries(cfMakeSyntheticCraniofacialCohort PRIVATE cfShapeModelTestData CranioFaceIO)

set(_tmp ${PROJECT_BINARY_DIR}/Testing/Temporary/ShapeModelCLI)
set(_gen $<TARGET_FILE:cfMakeSyntheticCraniofacialCohort>)
file(MAKE_DIRECTORY ${_tmp})

add_test(NAME ShapeModelCLI.Cohort COMMAND ${_gen} ${_tmp}/cohort 8)
# The CLIs never overwrite a non-empty output folder: clear the last run's evaluation first.
add_test(NAME ShapeModelCLI.Clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${_tmp}/evaluation)
set_tests_properties(ShapeModelCLI.Clean PROPERTIES FIXTURES_SETUP ShapeModelCohort)
cf_test_timeout(_cf_timeout 60)
set_tests_properties(ShapeModelCLI.Cohort PROPERTIES FIXTURES_SETUP ShapeModelCohort TIMEOUT ${_cf_timeout})

cf_add_slicer_cli_invocation_test(BuildCraniofacialModel SlicerRun
  ARGS cohortDirectory=${_tmp}/cohort outputModel=${_tmp}/model.h5 numberOfModes=5)
set_tests_properties(BuildCraniofacialModel.SlicerRun PROPERTIES FIXTURES_REQUIRED ShapeModelCohort
  FIXTURES_SETUP ShapeModelModel)
# The same multi-stage run (read, align, PCA, calibrate, write) at a terminal: one progress line, no tags.
cf_add_slicer_cli_terminal_test(BuildCraniofacialModel TerminalProgress
  ARGS cohortDirectory=${_tmp}/cohort outputModel=${_tmp}/model-terminal.h5 numberOfModes=5)
set_tests_properties(BuildCraniofacialModel.TerminalProgress PROPERTIES FIXTURES_REQUIRED ShapeModelCohort)

set(_build $<TARGET_FILE:BuildCraniofacialModel>)
foreach(_case nan mismatch missing)
  add_test(NAME BuildCraniofacialModel.Bad_${_case}
    COMMAND ${CMAKE_COMMAND} "-DSETUP=${_gen};${_tmp}/bad_${_case};4;${_case}"
      "-DCOMMAND=${_build};${_tmp}/bad_${_case};${_tmp}/bad_${_case}.h5" -DEXPECT=subject_03
      -DOUTPUT=${_tmp}/bad_${_case}.h5 -P ${CMAKE_CURRENT_SOURCE_DIR}/cfExpectCLIFailure.cmake)
endforeach()
add_test(NAME BuildCraniofacialModel.Bad_TooFewSubjects
  COMMAND ${CMAKE_COMMAND} "-DSETUP=${_gen};${_tmp}/bad_few;2"
    "-DCOMMAND=${_build};${_tmp}/bad_few;${_tmp}/bad_few.h5" "-DEXPECT=at least 3"
    -DOUTPUT=${_tmp}/bad_few.h5 -P ${CMAKE_CURRENT_SOURCE_DIR}/cfExpectCLIFailure.cmake)
cf_test_timeout(_cf_timeout 60)
set_tests_properties(BuildCraniofacialModel.Bad_nan BuildCraniofacialModel.Bad_mismatch
  BuildCraniofacialModel.Bad_missing BuildCraniofacialModel.Bad_TooFewSubjects PROPERTIES
  LABELS "CLI" TIMEOUT ${_cf_timeout})

if(TARGET ReconstructFace)
  cf_add_slicer_cli_invocation_test(ReconstructFace SlicerRun
    ARGS inputModel=${_tmp}/model.h5 craniumMesh=${_tmp}/cohort/subject_01/cranium.vtk
      mandibleMesh=${_tmp}/cohort/subject_01/mandible.vtk outputFace=${_tmp}/face.vtp)
  set_tests_properties(ReconstructFace.SlicerRun PROPERTIES FIXTURES_REQUIRED "ShapeModelCohort;ShapeModelModel")
endif()
if(TARGET EvaluateCraniofacialModel)
  cf_add_slicer_cli_invocation_test(EvaluateCraniofacialModel SlicerRun
    ARGS cohortDirectory=${_tmp}/cohort outputDirectory=${_tmp}/evaluation perRegionTable=${_tmp}/loo_regions.csv
      meanErrorMesh=${_tmp}/loo_error.vtp specificitySamples=20)
  set_tests_properties(EvaluateCraniofacialModel.SlicerRun PROPERTIES FIXTURES_REQUIRED ShapeModelCohort)
endif()

# End to end with assertions on the results (model file, face accuracy, LOO error below the mean face's).
if(TARGET ReconstructFace AND TARGET EvaluateCraniofacialModel)
  # HDF5 damages a model's dataset the way the fuzzer did.
  find_package(HDF5 REQUIRED COMPONENTS C)
  cf_add_gtest(ShapeModel cfShapeModelCLIRegressionGTests SOURCES cfShapeModelCLIRegressionGTest.cxx
    LIBRARIES CranioFacePrediction CranioFaceIO ${HDF5_C_LIBRARIES})
  target_include_directories(cfShapeModelCLIRegressionGTests PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(cfShapeModelCLIRegressionGTests PRIVATE
    CF_COHORT_GENERATOR="$<TARGET_FILE:cfMakeSyntheticCraniofacialCohort>"
    CF_BUILD_CLI="$<TARGET_FILE:BuildCraniofacialModel>"
    CF_RECONSTRUCT_CLI="$<TARGET_FILE:ReconstructFace>"
    CF_EVALUATE_CLI="$<TARGET_FILE:EvaluateCraniofacialModel>")
  add_dependencies(cfShapeModelCLIRegressionGTests cfMakeSyntheticCraniofacialCohort BuildCraniofacialModel
    ReconstructFace EvaluateCraniofacialModel)
endif()
