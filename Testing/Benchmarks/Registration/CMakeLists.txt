if(TARGET CranioFaceRegistration)
  cf_add_benchmark(cfClosestPointBenchmark SOURCES cfClosestPointBenchmark.cxx LIBRARIES CranioFaceRegistration)
  cf_add_benchmark(cfRegistrationBenchmark SOURCES cfRegistrationBenchmark.cxx LIBRARIES CranioFaceRegistration)
  # One fit of a synthetic pair, for whole-process timers and for --trace (where the time goes).
  cf_add_benchmark(cfRegistrationTiming SOURCES cfRegistrationTiming.cxx LIBRARIES CranioFaceRegistration CranioFaceIO)
endif()
if(TARGET CranioFaceRegistration)
  # Ours against itk::PointSetToPointSetRegistrationMethod + BSplineTransform on the same pair.
  cf_add_benchmark(cfITKPeerRegistrationBenchmark SOURCES cfITKPeerRegistrationBenchmark.cxx
    LIBRARIES CranioFaceRegistration ${ITK_LIBRARIES})
endif()
