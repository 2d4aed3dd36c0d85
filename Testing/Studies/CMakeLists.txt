# Studies: programs that measure the method against the phantom's ground truth and write the tables of
# Documentation/Results.md. Not part of ctest (a full study takes tens of minutes); the demo runs a small one.
if(NOT TARGET CranioFacePipeline OR NOT TARGET CranioFacePhantom OR NOT TARGET CranioFaceShapeModel)
  return()
endif()
add_executable(cfPhantomStudy cfPhantomStudy.cxx)
target_link_libraries(cfPhantomStudy PRIVATE CranioFacePipeline CranioFacePhantom CranioFaceShapeModel)
