# CLI regression tests of CraniofacialSurfaces: headsq baselines (skipped without the data) and bad input.
if(TARGET CraniofacialSurfaces AND TARGET CranioFaceIO AND TARGET HeadPhantom)
  # The closed-bite tests use the generic templates the PhantomTemplates fixture writes.
  cf_add_gtest(Surface cfCraniofacialSurfacesRegressionGTests
    SOURCES cfCraniofacialSurfacesRegressionGTest.cxx
    LIBRARIES CranioFaceIO CranioFaceRegistration
    PROPERTIES FIXTURES_REQUIRED PhantomTemplates)
  target_compile_definitions(cfCraniofacialSurfacesRegressionGTests PRIVATE
    CF_TEMPLATES="${PROJECT_BINARY_DIR}/share/CranioFace/templates"
    CF_HEADPHANTOM_CLI="$<TARGET_FILE:HeadPhantom>"
    CRANIOFACE_SURFACES_CLI="$<TARGET_FILE:CraniofacialSurfaces>"
    CRANIOFACE_SURFACE_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/Baseline")
  add_dependencies(cfCraniofacialSurfacesRegressionGTests CraniofacialSurfaces HeadPhantom)
endif()
