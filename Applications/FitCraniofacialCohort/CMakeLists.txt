# FitCraniofacialCohort: a folder (or list) of CTs + the templates -> one folder of fitted cranium / mandible / face
# per subject, resumable, in parallel; optionally the skull-face model (3D Slicer CLI module).
if(NOT TARGET CranioFacePipeline)
  return()
endif()
cf_add_cli(FitCraniofacialCohort SOURCES FitCraniofacialCohort.cxx LIBRARIES CranioFaceCLIOptions CranioFacePipeline
  CranioFacePrediction)
