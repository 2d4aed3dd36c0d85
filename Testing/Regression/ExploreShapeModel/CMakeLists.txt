# Regression tests of ExploreShapeModel on a small skull-face model (8 subjects of cfMakeSyntheticCraniofacialCohort,
# Testing/Regression/ShapeModel, built by BuildCraniofacialModel): run the way 3D Slicer runs it, then the files it
# writes checked against the model (cfExploreShapeModelCLIRegressionGTest), and bad inputs.
if(NOT TARGET ExploreShapeModel OR NOT TARGET BuildCraniofacialModel)
  return()
endif()
set(_tmp ${PROJECT_BINARY_DIR}/Testing/Temporary/ExploreShapeModelCLI)
file(MAKE_DIRECTORY ${_tmp})
# cfMakeSyntheticCraniofacialCohort is defined in Testing/Regression/ShapeModel (added after this folder, which
# generator expressions do not mind).
add_test(NAME ExploreShapeModelCLI.Model
  COMMAND ${CMAKE_COMMAND} -E env sh -c
    "\"$1\" \"$3/cohort\" 8 && \"$2\" \"$3/cohort\" \"$3/model.h5\" --numberOfModes 5 --quiet"
    sh $<TARGET_FILE:cfMakeSyntheticCraniofacialCohort> $<TARGET_FILE:BuildCraniofacialModel> ${_tmp})
cf_test_timeout(_cf_timeout 120)
set_tests_properties(ExploreShapeModelCLI.Model PROPERTIES FIXTURES_SETUP ExploreShapeModelModel TIMEOUT ${_cf_timeout})

cf_add_slicer_cli_invocation_test(ExploreShapeModel SlicerRun
  ARGS inputModel=${_tmp}/model.h5 outputMean=${_tmp}/slicer_mean.vtp outputMinus=${_tmp}/slicer_minus.vtp
    outputPlus=${_tmp}/slicer_plus.vtp varianceTable=${_tmp}/slicer_variance.csv
    variancePlot=${_tmp}/slicer_variance.svg outputSkullPlus=${_tmp}/slicer_skull.vtp
    outputFacePlus=${_tmp}/slicer_face.vtp mode=2)
set_tests_properties(ExploreShapeModel.SlicerRun PROPERTIES FIXTURES_REQUIRED ExploreShapeModelModel)

cf_add_gtest(ShapeModel cfExploreShapeModelCLIRegressionGTests SOURCES cfExploreShapeModelCLIRegressionGTest.cxx
  LIBRARIES CranioFacePrediction CranioFaceIO VTK::IOLegacy
  PROPERTIES FIXTURES_REQUIRED ExploreShapeModelModel LABELS CLI)
target_include_directories(cfExploreShapeModelCLIRegressionGTests PRIVATE
  ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
target_compile_definitions(cfExploreShapeModelCLIRegressionGTests PRIVATE
  CF_EXPLORE_CLI="$<TARGET_FILE:ExploreShapeModel>" CF_EXPLORE_MODEL="${_tmp}/model.h5")
add_dependencies(cfExploreShapeModelCLIRegressionGTests ExploreShapeModel)
