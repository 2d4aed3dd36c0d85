if(NOT TARGET CranioFacePhantom)
  return()
endif()
# Not a test: the program behind Documentation/Scripts/phantom/make_pictures.sh.
add_executable(cfPhantomPictures cfPhantomPictures.cxx cfPhantomPicturesIO.cxx)
target_link_libraries(cfPhantomPictures PRIVATE CranioFacePhantom)
if(EXISTS ${PROJECT_SOURCE_DIR}/Modules/Phantom/include/cfHeadPhantomGroundTruth.h)
  target_compile_definitions(cfPhantomPictures PRIVATE CF_PICTURES_WITH_GT=1)
endif()
