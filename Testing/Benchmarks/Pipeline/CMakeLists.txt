if(TARGET CranioFacePipeline AND TARGET CranioFacePhantom)
  cf_add_benchmark(cfSubjectPipelineBenchmark SOURCES cfSubjectPipelineBenchmark.cxx
    LIBRARIES CranioFacePipeline CranioFacePhantom)
  if(TARGET cfSubjectPipelineBenchmark)
    target_include_directories(cfSubjectPipelineBenchmark PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
  endif()
endif()
