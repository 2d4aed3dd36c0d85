cf_add_module(Core
  SOURCES src/cfTriangleMesh.cxx src/cfMeshMeasures.cxx src/cfVTKMeshBridge.cxx src/cfCraniofacialPart.cxx
    src/cfLandmark.cxx src/cfResourceLimits.cxx
  ITK ITKCommon
  VTK CommonCore CommonDataModel CommonMath
  PRIVATE_VTK FiltersCore
  LIBRARIES Eigen3::Eigen)

cf_add_gtest(Core cfCoreGTests SOURCES test/cfTriangleMeshGTest.cxx test/cfVTKBridgeGTest.cxx test/cfFieldOfViewGTest.cxx
  test/cfStringUtilitiesGTest.cxx test/cfResourceLimitsGTest.cxx)
