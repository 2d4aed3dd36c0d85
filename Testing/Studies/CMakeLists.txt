# Studies: programs that measure the method against the phantom's ground truth and write the tables of
# Documentation/Results.md. Not part of ctest (a full study takes tens of minutes); the demo runs a small one.
if(NOT TARGET CranioFacePipeline OR NOT TARGET CranioFacePhantom OR NOT TARGET CranioFacePrediction)
  return()
endif()
add_executable(cfPhantomStudy cfPhantomStudy.cxx)
target_link_libraries(cfPhantomStudy PRIVATE CranioFacePipeline CranioFacePhantom CranioFacePrediction)
target_include_directories(cfPhantomStudy PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)

find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  InteractionStyle IOImage)
if(TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType AND TARGET VTK::RenderingAnnotation)
  add_executable(cfRenderStudyPictures cfRenderStudyPictures.cxx)
  target_include_directories(cfRenderStudyPictures PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
  target_link_libraries(cfRenderStudyPictures PRIVATE CranioFaceIO VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::RenderingFreeType VTK::RenderingAnnotation VTK::InteractionStyle VTK::IOImage)
  vtk_module_autoinit(TARGETS cfRenderStudyPictures
    MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle)
endif()

# A HeadPhantom cohort's surfaces against the truth: the mandible split and the skin (issue 13's targets).
add_executable(cfEvaluateCohortSurfaces cfEvaluateCohortSurfaces.cxx)
target_link_libraries(cfEvaluateCohortSurfaces PRIVATE CranioFacePipeline nlohmann_json::nlohmann_json)
target_include_directories(cfEvaluateCohortSurfaces PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
