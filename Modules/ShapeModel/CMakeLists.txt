# Statistical skull-face models: representer (mesh <-> vector), Procrustes, PCA / PPCA with missing data,
# the model data object with statismo v0.9 HDF5 IO, face-from-skull reconstruction and evaluation.
# HDF5 (libhdf5-dev, Debian 12; already pulled in by ITK's package) stores the models.
find_package(HDF5 REQUIRED COMPONENTS C)

cf_add_module(ShapeModel
  SOURCES
    src/cfShapeRepresenter.cxx
    src/cfShapeSampleSet.cxx
    src/cfShapeModel.cxx
    src/cfPCAShapeModelEstimator.cxx
    src/cfGeneralizedProcrustesFilter.cxx
    src/cfShapeModelHDF5IO.cxx
    src/cfFaceFromSkullReconstructor.cxx
    src/cfFacePredictionCalibrator.cxx
    src/cfShapeModelEvaluation.cxx
    src/cfCSVTable.cxx
  DEPENDS Core)
target_include_directories(CranioFaceShapeModel PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(CranioFaceShapeModel PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(CranioFaceShapeModel PRIVATE ${HDF5_DEFINITIONS})


cf_add_gtest(ShapeModel cfShapeModelGTests
  SOURCES
    test/cfShapeModelTestData.cxx
    test/cfShapeRepresenterGTest.cxx
    test/cfPCAShapeModelEstimatorGTest.cxx
    test/cfGeneralizedProcrustesFilterGTest.cxx
    test/cfShapeModelHDF5IOGTest.cxx
    test/cfFaceFromSkullReconstructorGTest.cxx
    test/cfFacePredictionCalibratorGTest.cxx
    test/cfShapeModelEvaluationGTest.cxx
  LIBRARIES ${HDF5_C_LIBRARIES})
if(TARGET cfShapeModelGTests)
  target_include_directories(cfShapeModelGTests PRIVATE ${HDF5_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
