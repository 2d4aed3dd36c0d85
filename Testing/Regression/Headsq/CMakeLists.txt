# Real data: the generic face template fitted onto the skin of VTK's headsq CT with the landmarks of
# Testing/Data/headsq/headsq-face.mrk.json (skips when headsq is not in CRANIOFACE_DATA_DIR).
# Documentation/HeadsqFaceFit.md gives the figures and the matching TemplateMeshRegistration command.
if(TARGET CranioFacePipeline AND TARGET CranioFacePhantom)
  cf_add_gtest(Registration cfHeadsqFaceFitGTests
    SOURCES cfHeadsqFaceFitGTest.cxx
    LIBRARIES CranioFacePipeline CranioFacePhantom CranioFaceSurface CranioFaceIO CranioFacePipelineTestSupport)
  if(TARGET cfHeadsqFaceFitGTests)
    target_compile_definitions(cfHeadsqFaceFitGTests PRIVATE
      CRANIOFACE_HEADSQ_LANDMARKS="${PROJECT_SOURCE_DIR}/Testing/Data/headsq/headsq-face.mrk.json")
  endif()
endif()

# The picture of Documentation/HeadsqFaceFit.md (not a test): skin beside the fitted template's distance map.
find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  InteractionStyle IOImage)
if(TARGET CranioFaceIO AND TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType
   AND TARGET VTK::RenderingAnnotation AND TARGET VTK::IOImage)
  cf_add_picture_program(cfHeadsqFaceFitPicture SOURCES cfHeadsqFaceFitPicture.cxx
    LIBRARIES CranioFaceIO VTK::RenderingAnnotation)
endif()

# The pictures of a real CT's path to a predicted face (Documentation/YourOwnCT.md, the demo's report; not a test).
if(TARGET CranioFacePipeline AND TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType
   AND TARGET VTK::RenderingAnnotation AND TARGET VTK::IOImage)
  cf_add_picture_program(cfRealCTPictures SOURCES cfRealCTPictures.cxx
    LIBRARIES CranioFacePipeline CranioFaceRegistration CranioFaceIO CranioFaceTestSupport VTK::RenderingAnnotation)
endif()

# The demo's real-CT step (Testing/Scripts/real_ct.sh) on headsq; skipped without the data.
if(TARGET CranioFacePipeline)
  add_test(NAME RealCT.HeadsqUserPath
    COMMAND bash ${PROJECT_SOURCE_DIR}/Testing/Scripts/test_real_ct.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_BINARY_DIR}/Testing/Temporary/RealCT ${CRANIOFACE_DATA_DIR})
  cf_test_timeout(_cf_timeout 600)
  set_tests_properties(RealCT.HeadsqUserPath PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${_cf_timeout})
endif()

# headsq and headsq with a turned and moved header through ReconstructFace: both run; the differences are printed.
if(TARGET ReconstructFace AND TARGET HeadPhantom AND TARGET BuildCraniofacialModel)
  cf_add_gtest(Pipeline cfHeadsqPoseGTests SOURCES cfHeadsqPoseGTest.cxx LIBRARIES CranioFaceIO
    PROPERTIES LABELS CLI)
  if(TARGET cfHeadsqPoseGTests)
    target_include_directories(cfHeadsqPoseGTests PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
    add_dependencies(cfHeadsqPoseGTests ReconstructFace HeadPhantom BuildCraniofacialModel)
  endif()
endif()
