# The real head (Modules/Phantom/data/RealHead, built from the real skull of CRANIOFACE_DATA_DIR/real-skull by
# Testing/Tools/RealHead): its templates, and the cranium template fitted back onto the real skull (skips when the
# skull is not in CRANIOFACE_DATA_DIR), its face template fitted onto headsq's skin (skips without headsq).
# Documentation/RealHead.md gives the figures.
if(TARGET CranioFacePipeline AND TARGET CranioFacePhantom)
  cf_add_gtest(Phantom cfRealHeadGTests
    SOURCES cfRealHeadGTest.cxx
    LIBRARIES CranioFacePipeline CranioFacePhantom CranioFaceSurface CranioFaceIO nlohmann_json::nlohmann_json
      CranioFacePipelineTestSupport)
  if(TARGET cfRealHeadGTests)
    target_compile_definitions(cfRealHeadGTests PRIVATE
      CRANIOFACE_REAL_HEAD_DATA="${PROJECT_SOURCE_DIR}/Modules/Phantom/data/RealHead"
      CRANIOFACE_HEADSQ_LANDMARKS="${PROJECT_SOURCE_DIR}/Testing/Data/headsq/headsq-face.mrk.json")
  endif()
endif()
