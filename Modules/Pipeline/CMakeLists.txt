# The method's steps composed: the templates folder (read, written, built from a reference subject), CT → fitted
# templates (surfaces + three fits), given surfaces → fitted templates, a cohort of CTs fitted in parallel and
# resumably, the cohort reader and the skull-face model building shared by the CLIs.
cf_add_module(Pipeline
  SOURCES
    src/cfCraniofacialTemplates.cxx
    src/cfCraniofacialTemplateFittingFilter.cxx
    src/cfCraniofacialSurfacesFittingFilter.cxx
    src/cfCraniofacialCohortReader.cxx
    src/cfCraniofacialModelBuilder.cxx
    src/cfCraniofacialCohortFitter.cxx
    src/cfCraniofacialTemplateBuilder.cxx
    src/cfTemplateBoneSplitFilter.cxx
    src/cfSkullFaceModelSkull.cxx
    src/cfClosedBiteSplit.cxx
  DEPENDS Core Surface Registration ShapeModel Prediction
  PRIVATE_DEPENDS IO
  ITK ITKMesh
  BUILD_ONLY nlohmann_json::nlohmann_json)

# The tests take their subjects and templates from the phantom (CranioFacePipelineTestSupport: the generic templates,
# images and meshes that are not a head).
if(TARGET CranioFacePhantom)
  cf_add_gtest(Pipeline cfPipelineGTests
    SOURCES test/cfCraniofacialTemplateFittingFilterGTest.cxx test/cfCraniofacialCohortFitterGTest.cxx
      test/cfCraniofacialTemplateBuilderGTest.cxx test/cfTemplateBoneSplitFilterGTest.cxx
      test/cfCraniofacialSurfacesFittingFilterGTest.cxx test/cfSkullFaceModelSkullGTest.cxx
    LIBRARIES CranioFacePhantom CranioFacePipelineTestSupport)
endif()
