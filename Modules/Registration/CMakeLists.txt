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
    ITKIOTransformMatlab)

cf_add_gtest(Registration cfRegistrationTransformGTests
  SOURCES test/cfOctreeTrilinearTransformGTest.cxx test/cfTriangleMeshPointLocatorGTest.cxx
          test/cfSparseLevenbergMarquardtOptimizerGTest.cxx
  LIBRARIES CranioFaceTestSupport)
cf_add_gtest(Registration cfRegistrationFilterGTests
  SOURCES test/cfMeshToMeshRegistrationFilterGTest.cxx test/cfTemplatePoseSearchGTest.cxx
  LIBRARIES CranioFaceTestSupport)
