if(TARGET CranioFacePhantom)
  cf_add_benchmark(cfPhantomBenchmark SOURCES cfPhantomBenchmark.cxx LIBRARIES CranioFacePhantom)
endif()
