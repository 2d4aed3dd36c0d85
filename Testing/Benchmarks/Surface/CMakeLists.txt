# Iso-surface throughput against vtkFlyingEdges3D, and the CraniofacialSurfaces CLI's peak memory.
if(TARGET CranioFaceSurface)
  cf_add_benchmark(cfIsoSurfaceBenchmark SOURCES cfIsoSurfaceBenchmark.cxx LIBRARIES CranioFaceSurface)
  target_include_directories(cfIsoSurfaceBenchmark PRIVATE ${PROJECT_SOURCE_DIR}/Modules/Surface/test)
  if(TARGET CraniofacialSurfaces AND TARGET CranioFaceIO)
    cf_add_benchmark(cfCraniofacialSurfacesMemoryBenchmark SOURCES cfCraniofacialSurfacesMemoryBenchmark.cxx
      LIBRARIES CranioFaceSurface CranioFaceIO)
    target_include_directories(cfCraniofacialSurfacesMemoryBenchmark PRIVATE
      ${PROJECT_SOURCE_DIR}/Modules/Surface/test ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
    target_compile_definitions(cfCraniofacialSurfacesMemoryBenchmark PRIVATE
      CRANIOFACE_SURFACES_CLI="$<TARGET_FILE:CraniofacialSurfaces>")
    add_dependencies(cfCraniofacialSurfacesMemoryBenchmark CraniofacialSurfaces)
  endif()
endif()
