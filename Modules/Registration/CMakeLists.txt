# HDF5 (linked privately): ReadFromFile checks an .h5 transform file through HDF5's C API before ITK reads it.
find_package(HDF5 REQUIRED COMPONENTS C)

cf_add_module(Registration
  SOURCES
    src/cfOctreeTrilinearTransform.cxx
    src/cfTriangleMeshPointLocator.cxx
    src/cfSparseLevenbergMarquardtOptimizer.cxx
    src/cfMeshToMeshRegistrationFilter.cxx
    src/cfTemplatePoseSearch.cxx
  DEPENDS Core
  ITK ITKTransform ITKMesh ITKDisplacementField
  PRIVATE_ITK ITKTransformFactory ITKIOTransformBase ITKIOTransformHDF5 ITKIOTransformInsightLegacy
    ITKIOTransformMatlab
  PRIVATE_LIBRARIES HDF5::HDF5)

cf_add_gtest(Registration cfRegistrationTransformGTests
  SOURCES test/cfOctreeTrilinearTransformGTest.cxx test/cfTriangleMeshPointLocatorGTest.cxx
          test/cfSparseLevenbergMarquardtOptimizerGTest.cxx
  LIBRARIES CranioFaceTestSupport HDF5::HDF5)
cf_add_gtest(Registration cfRegistrationFilterGTests
  SOURCES test/cfMeshToMeshRegistrationFilterGTest.cxx test/cfTemplatePoseSearchGTest.cxx
  LIBRARIES CranioFaceTestSupport)
