# ReconstructFace: model + skull (fitted meshes, raw skull surfaces or the CT) -> predicted face with PredictedStd
# (3D Slicer CLI module). The raw paths fit the templates with the Pipeline module first.
if(NOT TARGET CranioFacePipeline)
  return()
endif()
cf_add_cli(ReconstructFace SOURCES ReconstructFace.cxx LIBRARIES CranioFaceCLIOptions CranioFacePipeline
  CranioFacePrediction)
