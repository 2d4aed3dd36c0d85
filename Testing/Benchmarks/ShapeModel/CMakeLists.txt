if(TARGET CranioFaceShapeModel)
  cf_add_benchmark(cfShapeModelBenchmark SOURCES cfShapeModelBenchmark.cxx LIBRARIES CranioFaceShapeModel)
endif()
