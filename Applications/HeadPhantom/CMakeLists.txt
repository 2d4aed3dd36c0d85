# HeadPhantom: synthetic head CTs with ground truth (one subject, a cohort, the generic templates).
cf_add_cli(HeadPhantom SOURCES HeadPhantom.cxx cfHeadPhantomCLIOptions.cxx LIBRARIES CranioFaceCLIOptions CranioFacePhantom CranioFaceIO)
if(TARGET HeadPhantom)
  # Slicer-style run of one small subject. The canonical meshes come from the test cache (built by the
  # Phantom.Templates fixture, Modules/Phantom/CMakeLists.txt), so the run does not build them again.
  cf_add_slicer_cli_invocation_test(HeadPhantom SlicerRun
    ARGS seed=7 index=2 spacing=3 noiseSigma=20 outputVolume=HeadPhantomSlicerRun.nrrd
      faceTemplateMesh=HeadPhantomSlicerRunFace.vtk landmarks=HeadPhantomSlicerRun.mrk.json)
  if(TEST HeadPhantom.SlicerRun)
    set_tests_properties(HeadPhantom.SlicerRun PROPERTIES
      ENVIRONMENT "CRANIOFACE_PHANTOM_CACHE_DIR=${PROJECT_BINARY_DIR}/Testing/Temporary/phantom-cache"
      FIXTURES_REQUIRED PhantomTemplates)
  endif()
endif()
