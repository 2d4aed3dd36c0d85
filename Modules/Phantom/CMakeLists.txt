# CranioFacePhantom: synthetic CT heads with ground truth (see README.md).
set(_cf_phantom_sources
  src/cfHeadAnatomy.cxx
  src/cfHeadPhantomLatentModel.cxx
  src/cfHeadPhantomCervicalSpine.cxx
  src/cfHeadPhantomSubject.cxx
  src/cfHeadPhantomImageSource.cxx)
foreach(_f cfHeadPhantomGroundTruth cfHeadPhantomOracle cfHeadPhantomAnthropometry)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${_f}.cxx)
    list(APPEND _cf_phantom_sources src/${_f}.cxx)
  endif()
endforeach()

# The cohort writer (files, Slicer markups, DICOM) needs IO; without IO the phantom itself still builds.
set(_cf_phantom_private_depends "")
if(TARGET CranioFaceIO)
  list(APPEND _cf_phantom_private_depends IO)
  list(APPEND _cf_phantom_sources src/cfHeadPhantomCohortWriter.cxx)
endif()
cf_add_module(Phantom
  SOURCES ${_cf_phantom_sources}
  DEPENDS Core
  PRIVATE_DEPENDS ${_cf_phantom_private_depends}
  ITK ITKCommon
  PRIVATE_ITK ITKSmoothing ITKIOImageBase ITKIONRRD ${CRANIOFACE_ITK_IO_MODULES}
  PRIVATE_VTK FiltersCore IOXML
  BUILD_ONLY nlohmann_json::nlohmann_json)
if(TARGET CranioFaceIO)
  target_compile_definitions(CranioFacePhantom PRIVATE CRANIOFACE_PHANTOM_WITH_IO=1)
endif()

# The fixture PhantomTemplates: the generic templates in the build tree (build/share/CranioFace/templates), written
# once (the same files as `HeadPhantom --templates`) and kept, for the tests of later steps (Pipeline CLIs, Surface,
# Examples); writing them also fills the canonical-mesh cache that every phantom test shares.
if(BUILD_TESTING AND TARGET CranioFaceIO)
  add_executable(cfWritePhantomTemplates test/cfWritePhantomTemplates.cxx)
  target_link_libraries(cfWritePhantomTemplates PRIVATE CranioFacePhantom)
  set_target_properties(cfWritePhantomTemplates PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME Phantom.Templates
    COMMAND cfWritePhantomTemplates ${PROJECT_BINARY_DIR}/share/CranioFace/templates
    WORKING_DIRECTORY ${CRANIOFACE_TEST_OUTPUT_DIR})
  cf_test_timeout(_cf_timeout 300)
  set_tests_properties(Phantom.Templates PROPERTIES
    FIXTURES_SETUP PhantomTemplates
    ENVIRONMENT "CRANIOFACE_PHANTOM_CACHE_DIR=${CRANIOFACE_TEST_OUTPUT_DIR}/phantom-cache"
    TIMEOUT ${_cf_timeout})
endif()

file(GLOB _cf_phantom_tests ${CMAKE_CURRENT_SOURCE_DIR}/test/*GTest.cxx)
if(_cf_phantom_tests)
  # After Phantom.Templates (above), which fills the canonical-mesh cache once, instead of every test process
  # building the meshes (about a minute each) at the same time.
  cf_add_gtest(Phantom cfPhantomGTests SOURCES ${_cf_phantom_tests} LIBRARIES $<TARGET_NAME_IF_EXISTS:CranioFaceIO>
    PROPERTIES FIXTURES_REQUIRED PhantomTemplates)
endif()

# The real head's data (the real skull's bone as distance grids, Modules/Phantom/data/RealHead, CC BY 3.0) is
# read at run time: from CRANIOFACE_PHANTOM_DATA_DIR, the installed share folder, or this source tree.
include(GNUInstallDirs)
target_compile_definitions(CranioFacePhantom PRIVATE
  CRANIOFACE_PHANTOM_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CRANIOFACE_PHANTOM_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/CranioFace/Phantom")
install(DIRECTORY data/RealHead DESTINATION ${CMAKE_INSTALL_DATADIR}/CranioFace/Phantom)
