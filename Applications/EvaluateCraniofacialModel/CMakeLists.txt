# EvaluateCraniofacialModel: cohort folder -> CSV tables and mean LOO error mesh (3D Slicer CLI module).
# Reads the cohort with the Pipeline module's cfCraniofacialCohortReader.
if(NOT TARGET CranioFacePipeline)
  return()
endif()
cf_add_cli(EvaluateCraniofacialModel SOURCES EvaluateCraniofacialModel.cxx
  LIBRARIES CranioFaceCLIOptions CranioFacePipeline CranioFacePrediction)
