# EvaluateCraniofacialModel: cohort folder -> CSV tables and mean LOO error mesh (3D Slicer CLI module).
# Reads the cohort with BuildCraniofacialModel's cfCraniofacialCohortReader.
if(NOT TARGET CranioFaceShapeModel)
  return()
endif()
set(_reader ${CMAKE_CURRENT_SOURCE_DIR}/../BuildCraniofacialModel)
cf_add_cli(EvaluateCraniofacialModel SOURCES EvaluateCraniofacialModel.cxx ${_reader}/cfCraniofacialCohortReader.cxx
  LIBRARIES CranioFaceShapeModel CranioFaceIO)
target_include_directories(EvaluateCraniofacialModel PRIVATE ${_reader})
