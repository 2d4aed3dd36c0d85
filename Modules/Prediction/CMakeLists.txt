# Face prediction from the skull on the generic shape model: the reconstructor (least squares, posterior with the
# skull warp, PLS), its cross-validated calibration and the calibration's group in the model file, and the
# evaluation of skull-face models (CSV tables through the IO module's CSVTable).
cf_add_module(Prediction
  SOURCES
    src/cfSkullWarpSettings.cxx
    src/cfFaceCovariates.cxx
    src/cfFaceCovariateModel.cxx
    src/cfFacePredictionCalibration.cxx
    src/cfFacePredictionCalibrationHDF5IO.cxx
    src/cfFaceFromSkullReconstructor.cxx
    src/cfFacePredictionCalibrator.cxx
    src/cfShapeModelEvaluation.cxx
    src/cfFacePredictionEvaluationSummary.cxx
    src/cfSkullFaceModes.cxx
    src/cfShapeModelModesFiles.cxx
  DEPENDS Core IO ShapeModel
  ITK ITKCommon)

find_package(HDF5 REQUIRED COMPONENTS C)
cf_add_gtest(Prediction cfPredictionGTests
  SOURCES
    test/cfFacePredictionTestData.cxx
    test/cfFaceFromSkullReconstructorGTest.cxx
    test/cfFacePredictionCalibratorGTest.cxx
    test/cfShapeModelEvaluationGTest.cxx
    test/cfFacePredictionEvaluationSummaryGTest.cxx
    test/cfSkullFaceModesGTest.cxx
    test/cfShapeModelModesFilesGTest.cxx
    test/cfFaceCovariateModelGTest.cxx
  LIBRARIES cfShapeModelTestData ${HDF5_C_LIBRARIES})
if(TARGET cfPredictionGTests)
  # The tests edit model files with HDF5 itself (a file of an earlier layout).
  target_include_directories(cfPredictionGTests PRIVATE ${HDF5_INCLUDE_DIRS})
endif()
