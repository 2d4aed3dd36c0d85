# Test support, like ITK's TestKernel: what the module tests, the regression tests and the benchmarks share
# (README.md). For the build tree only (TEST_SUPPORT: static, neither installed nor exported), and added after the
# modules, since the phantom's templates need Phantom and Pipeline.
cf_add_module(TestSupport TEST_SUPPORT
  SOURCES src/cfSyntheticMeshes.cxx src/cfSampleStatistics.cxx src/cfNotAHeadImages.cxx
  DEPENDS Core)
# A library of its own, so that the tests of Core to Surface link the one above without Phantom and Pipeline.
if(TARGET CranioFacePipeline AND TARGET CranioFacePhantom)
  cf_add_module(PipelineTestSupport TEST_SUPPORT
    SOURCES src/cfPhantomTemplates.cxx
    DEPENDS TestSupport Phantom Pipeline)
endif()
