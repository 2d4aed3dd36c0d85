if(TARGET CranioFacePipeline AND TARGET CranioFacePhantom)
  cf_add_benchmark(cfSubjectPipelineBenchmark SOURCES cfSubjectPipelineBenchmark.cxx
    LIBRARIES CranioFacePipeline CranioFacePhantom CranioFacePipelineTestSupport)
endif()
