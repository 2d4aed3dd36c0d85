if(TARGET CranioFaceRegistration)
  cf_add_benchmark(cfClosestPointBenchmark SOURCES cfClosestPointBenchmark.cxx LIBRARIES CranioFaceRegistration)
endif()
