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
set(_cf_phantom_depends Core)
if(TARGET CranioFaceIO)
  list(APPEND _cf_phantom_depends IO)
  list(APPEND _cf_phantom_sources src/cfHeadPhantomCohortWriter.cxx)
endif()
cf_add_module(Phantom
  SOURCES ${_cf_phantom_sources}
  DEPENDS ${_cf_phantom_depends}
  LIBRARIES nlohmann_json::nlohmann_json)
if(TARGET CranioFaceIO)
  target_compile_definitions(CranioFacePhantom PRIVATE CRANIOFACE_PHANTOM_WITH_IO=1)
endif()

file(GLOB _cf_phantom_tests ${CMAKE_CURRENT_SOURCE_DIR}/test/*.cxx)
if(_cf_phantom_tests)
  # After Phantom.Templates (Testing/Regression/Phantom), which fills the canonical-mesh cache once, instead
  # of every test process building the meshes (about a minute each) at the same time.
  cf_add_gtest(Phantom cfPhantomGTests SOURCES ${_cf_phantom_tests} PROPERTIES FIXTURES_REQUIRED PhantomTemplates)
endif()

# The real head's data (the real skull's bone as distance grids, Modules/Phantom/data/RealHead, CC BY 3.0) is
# read at run time: from CRANIOFACE_PHANTOM_DATA_DIR, the installed share folder, or this source tree.
include(GNUInstallDirs)
target_compile_definitions(CranioFacePhantom PRIVATE
  CRANIOFACE_PHANTOM_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CRANIOFACE_PHANTOM_INSTALLED_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/CranioFace/Phantom")
install(DIRECTORY data/RealHead DESTINATION ${CMAKE_INSTALL_DATADIR}/CranioFace/Phantom)
