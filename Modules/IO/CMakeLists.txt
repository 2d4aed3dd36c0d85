cf_add_module(IO
  SOURCES
    src/cfTemporaryOutputPath.cxx
    src/cfMeshFileChecks.cxx
    src/cfMeshFileReader.cxx
    src/cfMeshFileWriter.cxx
    src/cfMeshIO.cxx
    src/cfImageIO.cxx
    src/cfImageFileChecks.cxx
    src/cfLandmarkSet.cxx
    src/cfLandmarkIO.cxx
    src/cfCSVTable.cxx
  DEPENDS Core
  ITK ITKCommon ITKMesh
  PRIVATE_ITK ITKIOImageBase ITKIOGDCM ${CRANIOFACE_ITK_IO_MODULES}
  PRIVATE_VTK CommonExecutionModel CommonTransforms FiltersGeneral IOGeometry IOLegacy IOPLY IOXML
  BUILD_ONLY nlohmann_json::nlohmann_json)

# cfImageIO.cxx checks DICOM slices with GDCM itself (the GDCM that ITK's GDCM IO is built on).
target_include_directories(CranioFaceIO PRIVATE ${ITKGDCM_INCLUDE_DIRS})
target_link_libraries(CranioFaceIO PRIVATE ${ITKGDCM_LIBRARIES})

cf_add_gtest(IO cfIOGTests
  SOURCES test/cfMeshIOGTest.cxx test/cfLandmarkIOGTest.cxx test/cfImageIOGTest.cxx test/cfTemporaryOutputPathGTest.cxx
    test/cfReadTemplateMeshGTest.cxx test/cfDamagedMeshFilesGTest.cxx
  LIBRARIES CranioFaceTestSupport)
# The markups schema test reads shared/reference beside the source tree.
if(TARGET cfIOGTests)
  target_compile_definitions(cfIOGTests PRIVATE CRANIOFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The DICOM tests re-encode written slices (explicit VR, JPEG lossless) with GDCM.
  target_include_directories(cfIOGTests PRIVATE ${ITKGDCM_INCLUDE_DIRS})
  target_link_libraries(cfIOGTests PRIVATE ${ITKGDCM_LIBRARIES})
endif()
cf_add_gtest(IO cfIOFactoryGTests SOURCES test/cfIOFactoryGTest.cxx)
