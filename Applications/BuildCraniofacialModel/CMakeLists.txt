# BuildCraniofacialModel: cohort folder -> statismo .h5 skull-face model (3D Slicer CLI module).
# cfCraniofacialCohortReader (cohort folder -> ShapeSampleSet) is shared with ReconstructFace and
# EvaluateCraniofacialModel; it needs IO and ShapeModel, which have no common module yet.
if(NOT TARGET CranioFaceShapeModel)
  return()
endif()
cf_add_cli(BuildCraniofacialModel SOURCES BuildCraniofacialModel.cxx cfCraniofacialCohortReader.cxx
  LIBRARIES CranioFaceShapeModel CranioFaceIO)
target_include_directories(BuildCraniofacialModel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
