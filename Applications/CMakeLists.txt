# The CLI library shared by every CLI, the option groups several CLIs declare (Options), then one folder per 3D
# Slicer CLI module. A CLI whose modules are not part of this build (see CRANIOFACE_MODULES) is skipped.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/CLI/CMakeLists.txt AND TARGET CranioFaceIO)
  add_subdirectory(CLI)
  if(TARGET CranioFacePipeline AND TARGET CranioFacePrediction)
    add_subdirectory(Options)
  endif()
endif()
foreach(_app HeadPhantom CraniofacialSurfaces TemplateMeshRegistration BuildCraniofacialModel ReconstructFace
    EvaluateCraniofacialModel FitCraniofacialCohort BuildCraniofacialTemplates ExploreShapeModel)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_app}/CMakeLists.txt AND TARGET CranioFaceCLI)
    add_subdirectory(${_app})
  endif()
endforeach()
