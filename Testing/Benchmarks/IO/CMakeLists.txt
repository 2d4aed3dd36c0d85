if(TARGET CranioFaceIO)
  cf_add_benchmark(cfMeshIOBenchmark SOURCES cfMeshIOBenchmark.cxx LIBRARIES CranioFaceIO)
endif()
