# BuildCraniofacialTemplates: a reference subject (a CT, or its cranium, mandible and skin meshes) + the generic
# templates -> a templates folder at template resolution with landmarks and face regions (3D Slicer CLI module).
# Its regression tests are in Testing/Regression/Templates.
if(NOT TARGET CranioFacePipeline)
  return()
endif()
cf_add_cli(BuildCraniofacialTemplates SOURCES BuildCraniofacialTemplates.cxx LIBRARIES CranioFaceCLIOptions CranioFacePipeline)
