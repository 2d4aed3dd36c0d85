# ReconstructFace: model + fitted skull meshes -> predicted face with PredictedStd (3D Slicer CLI module).
if(NOT TARGET CranioFaceShapeModel)
  return()
endif()
cf_add_cli(ReconstructFace SOURCES ReconstructFace.cxx LIBRARIES CranioFaceShapeModel CranioFaceIO)
