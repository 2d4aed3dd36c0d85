# Statistical shape models: representer (mesh <-> vector), Procrustes, PCA / PPCA with missing data, the model
# data object with statismo v0.9 HDF5 IO. Face prediction built on it is the Prediction module's.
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
    src/cfShapeModelModes.cxx
  DEPENDS Core
  ITK ITKCommon
  PRIVATE_LIBRARIES HDF5::HDF5)

if(BUILD_TESTING)
  # Synthetic cohorts with a known truth, one library for the ShapeModel and Prediction tests and the CLI
  # regression tests' cohort generator (not installed).
  add_library(cfShapeModelTestData STATIC test/cfShapeModelTestData.cxx)
  target_include_directories(cfShapeModelTestData PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(cfShapeModelTestData PUBLIC CranioFaceShapeModel)
endif()

cf_add_gtest(ShapeModel cfShapeModelGTests
  SOURCES
    test/cfShapeRepresenterGTest.cxx
    test/cfPCAShapeModelEstimatorGTest.cxx
    test/cfGeneralizedProcrustesFilterGTest.cxx
    test/cfShapeModelHDF5IOGTest.cxx
    test/cfShapeModelHDF5IOFileChecksGTest.cxx
    test/cfShapeModelModesGTest.cxx
  LIBRARIES cfShapeModelTestData ${HDF5_C_LIBRARIES})
if(TARGET cfShapeModelGTests)
  target_include_directories(cfShapeModelGTests PRIVATE ${HDF5_INCLUDE_DIRS})
  # Model files kept beside the tests (test/data/README.md).
  target_compile_definitions(cfShapeModelGTests PRIVATE CF_SHAPEMODEL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
endif()
