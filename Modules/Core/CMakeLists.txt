# HDF5 (libhdf5-dev, Debian 12; already pulled in by ITK's package): the checks every HDF5 reader shares
# (cfHDF5FileChecks.h, which does not include hdf5.h: linked privately).
find_package(HDF5 REQUIRED COMPONENTS C)

cf_add_module(Core
  SOURCES src/cfTriangleMesh.cxx src/cfMeshMeasures.cxx src/cfVTKMeshBridge.cxx src/cfCraniofacialPart.cxx
    src/cfLandmark.cxx src/cfResourceLimits.cxx src/cfHDF5FileChecks.cxx src/cfDirectedEdgeMap.cxx
  ITK ITKCommon
  VTK CommonCore CommonDataModel CommonMath
  PRIVATE_VTK FiltersCore
  LIBRARIES Eigen3::Eigen
  PRIVATE_LIBRARIES HDF5::HDF5)

cf_add_gtest(Core cfCoreGTests SOURCES test/cfTriangleMeshGTest.cxx test/cfVTKBridgeGTest.cxx test/cfFieldOfViewGTest.cxx
  test/cfStringUtilitiesGTest.cxx test/cfResourceLimitsGTest.cxx)
