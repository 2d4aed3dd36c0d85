if(TARGET CranioFacePrediction)
  cf_add_benchmark(cfShapeModelBenchmark SOURCES cfShapeModelBenchmark.cxx LIBRARIES CranioFacePrediction)
endif()
