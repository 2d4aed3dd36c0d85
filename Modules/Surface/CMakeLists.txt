# Surface extraction from CT: iso-surface, clean-up (connectivity, smoothing, decimation, remeshing to template
# resolution, plane clip),
# outer skin, mandible separation and the composite CraniofacialSurfacesFilter.
# Needs Core, and Registration's point locator (the soft-tissue depth check); reading files is the CLI's job
# (Modules/IO).
cf_add_module(Surface
  SOURCES
    src/cfIsoSurfaceExtraction.cxx
    src/cfIsoSurfaceMeshFilter.cxx
    src/cfTriangleMeshToTriangleMeshFilter.cxx
    src/cfMeshConnectivityFilter.cxx
    src/cfWindowedSincSmoothMeshFilter.cxx
    src/cfDecimateMeshFilter.cxx
    src/cfTemplateResolutionRemeshFilter.cxx
    src/cfPlaneClipMeshFilter.cxx
    src/cfVoxelConnectivity.cxx
    src/cfOuterSkinMaskImageFilter.cxx
    src/cfOuterSkinGreyImageFilter.cxx
    src/cfMandibleSeparationImageFilter.cxx
    src/cfMetalArtifactRegions.cxx
    src/cfLabelIsoSurfaceMeshFilter.cxx
    src/cfCTThresholdsCalculator.cxx
    src/cfCraniofacialSurfacesFilter.cxx
    src/cfSoftTissueDepth.cxx
  DEPENDS Core
  PRIVATE_DEPENDS Registration
  ITK ITKMesh ITKDistanceMap ITKThresholding ITKStatistics ITKMathematicalMorphology ITKBinaryMathematicalMorphology
  PRIVATE_VTK FiltersCore FiltersModeling)

cf_add_gtest(Surface cfSurfaceGTests
  SOURCES
    test/cfIsoSurfaceMeshFilterGTest.cxx
    test/cfMeshCleanupFiltersGTest.cxx
    test/cfCraniofacialSurfacesFilterGTest.cxx
    test/cfHeadsqSurfacesGTest.cxx
    test/cfTemplateResolutionRemeshFilterGTest.cxx
  LIBRARIES CranioFaceTestSupport)
