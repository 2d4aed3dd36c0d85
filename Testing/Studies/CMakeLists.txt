# Studies: programs that measure the method against the phantom's ground truth and write the tables of
# Documentation/Results.md. Not part of ctest (a full study takes tens of minutes); the demo runs a small one.
if(NOT TARGET CranioFacePipeline OR NOT TARGET CranioFacePhantom OR NOT TARGET CranioFacePrediction)
  return()
endif()
# In build/studies: not Slicer modules, so not in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/studies)
add_executable(cfPhantomStudy cfPhantomStudy.cxx)
target_link_libraries(cfPhantomStudy PRIVATE CranioFacePipeline CranioFacePhantom CranioFacePrediction
  CranioFaceTestSupport)

find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  InteractionStyle IOImage)
if(TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType AND TARGET VTK::RenderingAnnotation)
  cf_add_picture_program(cfRenderStudyPictures SOURCES cfRenderStudyPictures.cxx
    LIBRARIES CranioFaceIO VTK::RenderingAnnotation)
endif()

# A HeadPhantom cohort's surfaces against the truth: the mandible split and the skin (issue 13's targets).
add_executable(cfEvaluateCohortSurfaces cfEvaluateCohortSurfaces.cxx)
target_link_libraries(cfEvaluateCohortSurfaces PRIVATE CranioFacePipeline nlohmann_json::nlohmann_json
  CranioFaceTestSupport)
