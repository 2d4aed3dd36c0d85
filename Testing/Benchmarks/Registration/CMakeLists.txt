if(TARGET CranioFaceRegistration)
  # The synthetic meshes (spheres, bumpy ellipsoids) come from CranioFaceTestSupport, as the module tests' do.
  cf_add_benchmark(cfClosestPointBenchmark SOURCES cfClosestPointBenchmark.cxx
    LIBRARIES CranioFaceRegistration CranioFaceTestSupport)
  cf_add_benchmark(cfRegistrationBenchmark SOURCES cfRegistrationBenchmark.cxx
    LIBRARIES CranioFaceRegistration CranioFaceTestSupport)
  # One fit of a synthetic pair, for whole-process timers and for --trace (where the time goes).
  cf_add_benchmark(cfRegistrationTiming SOURCES cfRegistrationTiming.cxx
    LIBRARIES CranioFaceRegistration CranioFaceIO CranioFaceTestSupport)
  # Ours against itk::PointSetToPointSetRegistrationMethod + BSplineTransform on the same pair.
  cf_add_benchmark(cfITKPeerRegistrationBenchmark SOURCES cfITKPeerRegistrationBenchmark.cxx
    LIBRARIES CranioFaceRegistration CranioFaceTestSupport ${ITK_LIBRARIES})
endif()
