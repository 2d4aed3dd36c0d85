# The method's steps composed per subject: the templates folder, CT → fitted templates (surfaces + three fits).
cf_add_module(Pipeline
  SOURCES
    src/cfCraniofacialTemplates.cxx
    src/cfCraniofacialTemplateFittingFilter.cxx
  DEPENDS Core IO Surface Registration ShapeModel
  LIBRARIES nlohmann_json::nlohmann_json)

# The tests take their subjects and templates from the phantom.
if(TARGET CranioFacePhantom)
  cf_add_gtest(Pipeline cfPipelineGTests
    SOURCES test/cfCraniofacialTemplateFittingFilterGTest.cxx
    LIBRARIES CranioFacePhantom)
endif()
