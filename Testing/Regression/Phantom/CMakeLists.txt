if(NOT TARGET CranioFacePhantom)
  return()
endif()
# Not a test: the program behind Documentation/Scripts/phantom/make_pictures.sh.
add_executable(cfPhantomPictures cfPhantomPictures.cxx cfPhantomPicturesIO.cxx)
target_link_libraries(cfPhantomPictures PRIVATE CranioFacePhantom)
if(EXISTS ${PROJECT_SOURCE_DIR}/Modules/Phantom/include/cfHeadPhantomGroundTruth.h)
  target_compile_definitions(cfPhantomPictures PRIVATE CF_PICTURES_WITH_GT=1)
endif()

# The HeadPhantom CLI: cohort, one subject, templates, bad input. The fixture PhantomTemplates (the generic templates
# in the build tree and the canonical-mesh cache) is set up by the Phantom module's Phantom.Templates.
if(TARGET HeadPhantom)
  cf_add_gtest(Phantom cfHeadPhantomCLIRegressionGTests
    SOURCES cfHeadPhantomCLIRegressionGTest.cxx cfHeadPhantomCohortWriterGTest.cxx
    LIBRARIES CranioFaceIO nlohmann_json::nlohmann_json
    PROPERTIES FIXTURES_REQUIRED PhantomTemplates)
  target_compile_definitions(cfHeadPhantomCLIRegressionGTests PRIVATE
    CRANIOFACE_HEADPHANTOM_CLI="$<TARGET_FILE:HeadPhantom>")
  add_dependencies(cfHeadPhantomCLIRegressionGTests HeadPhantom)
endif()

# Not a test: the 3D pictures of Documentation/Scripts/phantom/make_pictures.sh (VTK rendering, which the
# libraries do not need, so it is found here only).
find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle IOImage)
if(TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType AND TARGET VTK::IOImage)
  cf_add_picture_program(cfPhantomRender3D SOURCES cfPhantomRender3D.cxx LIBRARIES CranioFacePhantom)
endif()
