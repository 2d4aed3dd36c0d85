# ExploreShapeModel: any statismo model file -> its mean and modes as meshes, the explained variance as a table and
# a plot, and for a skull-face model the face of each skull mode (3D Slicer CLI module). The modes are the
# ShapeModel module's (ShapeModelModes), the skull's modes and their faces the Prediction module's (SkullFaceModes).
if(NOT TARGET CranioFaceCLIOptions)
  return()
endif()
cf_add_cli(ExploreShapeModel SOURCES ExploreShapeModel.cxx LIBRARIES CranioFaceCLIOptions CranioFacePrediction)
