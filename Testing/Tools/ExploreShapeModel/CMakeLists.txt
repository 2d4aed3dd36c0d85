# cfShapeModelModesPictures: the pictures of Documentation/ExploreShapeModel.md (make_mode_pictures.sh), a model's
# first modes rendered off screen with Testing/Regression/Common/cfOffscreenRendering.h.
find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle IOImage)
if(NOT TARGET CranioFacePrediction OR NOT TARGET VTK::RenderingOpenGL2 OR NOT TARGET VTK::RenderingFreeType
    OR NOT TARGET VTK::IOImage)
  return()
endif()
add_executable(cfShapeModelModesPictures cfShapeModelModesPictures.cxx)
target_include_directories(cfShapeModelModesPictures PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
target_link_libraries(cfShapeModelModesPictures PRIVATE CranioFacePrediction VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle VTK::IOImage)
vtk_module_autoinit(TARGETS cfShapeModelModesPictures MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType
  VTK::InteractionStyle)
set_target_properties(cfShapeModelModesPictures PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
