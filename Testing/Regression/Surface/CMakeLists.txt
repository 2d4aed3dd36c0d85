# CLI regression tests of CraniofacialSurfaces: headsq baselines (skipped without the data) and bad input.
if(TARGET CraniofacialSurfaces AND TARGET CranioFaceIO)
  cf_add_gtest(Surface cfCraniofacialSurfacesRegressionGTests
    SOURCES cfCraniofacialSurfacesRegressionGTest.cxx
    LIBRARIES CranioFaceIO)
  target_compile_definitions(cfCraniofacialSurfacesRegressionGTests PRIVATE
    CRANIOFACE_SURFACES_CLI="$<TARGET_FILE:CraniofacialSurfaces>"
    CRANIOFACE_SURFACE_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/Baseline")
  add_dependencies(cfCraniofacialSurfacesRegressionGTests CraniofacialSurfaces)
endif()
