# BuildCraniofacialModel: cohort folder -> statismo .h5 skull-face model (3D Slicer CLI module). The cohort reader
# and the model building are the Pipeline module's (shared with FitCraniofacialCohort, EvaluateCraniofacialModel).
if(NOT TARGET CranioFacePipeline)
  return()
endif()
cf_add_cli(BuildCraniofacialModel SOURCES BuildCraniofacialModel.cxx LIBRARIES CranioFaceCLIOptions CranioFacePipeline CranioFacePrediction)
