if(NOT TARGET CranioFacePhantom)
  return()
endif()
# Not a test: the program behind Documentation/Scripts/phantom/make_pictures.sh.
add_executable(cfPhantomPictures cfPhantomPictures.cxx cfPhantomPicturesIO.cxx)
target_link_libraries(cfPhantomPictures PRIVATE CranioFacePhantom)
if(EXISTS ${PROJECT_SOURCE_DIR}/Modules/Phantom/include/cfHeadPhantomGroundTruth.h)
  target_compile_definitions(cfPhantomPictures PRIVATE CF_PICTURES_WITH_GT=1)
endif()

# The HeadPhantom CLI: cohort, one subject, templates, bad input.
if(TARGET HeadPhantom)
  cf_add_gtest(Phantom cfHeadPhantomCLIRegressionGTests
    SOURCES cfHeadPhantomCLIRegressionGTest.cxx cfHeadPhantomCohortWriterGTest.cxx
    LIBRARIES CranioFaceIO nlohmann_json::nlohmann_json
    PROPERTIES FIXTURES_REQUIRED PhantomTemplates)
  target_compile_definitions(cfHeadPhantomCLIRegressionGTests PRIVATE
    CRANIOFACE_HEADPHANTOM_CLI="$<TARGET_FILE:HeadPhantom>")
  add_dependencies(cfHeadPhantomCLIRegressionGTests HeadPhantom)

  # The generic templates in the build tree (build/share/CranioFace/templates), made once with
  # `HeadPhantom --template` and kept; later steps' tests can require the fixture PhantomTemplates. It also
  # fills the canonical-mesh cache that the other phantom CLI tests share.
  if(BUILD_TESTING)
    add_test(NAME Phantom.Templates
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:HeadPhantom>
        -DOUTPUT=${PROJECT_BINARY_DIR}/share/CranioFace/templates
        -P ${CMAKE_CURRENT_SOURCE_DIR}/MakeTemplates.cmake
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
    set_tests_properties(Phantom.Templates PROPERTIES
      FIXTURES_SETUP PhantomTemplates
      ENVIRONMENT "CRANIOFACE_PHANTOM_CACHE_DIR=${PROJECT_BINARY_DIR}/Testing/Temporary/phantom-cache"
      TIMEOUT 300)
  endif()
endif()

# Not a test: the 3D pictures of Documentation/Scripts/phantom/make_pictures.sh (VTK rendering, which the
# libraries do not need, so it is found here only).
# VTK's imported rendering targets were defined at the top level, where their link interface (X11::X11,
# GLEW::GLEW, ...) is looked up: find those here and make them global.
foreach(_pkg X11 GLEW OpenGL Freetype)
  find_package(${_pkg} QUIET)
endforeach()
foreach(_t X11::X11 GLEW::GLEW OpenGL::GL OpenGL::OpenGL OpenGL::GLX Freetype::Freetype)
  if(TARGET ${_t})
    get_target_property(_global ${_t} IMPORTED_GLOBAL)
    if(NOT _global)
      set_target_properties(${_t} PROPERTIES IMPORTED_GLOBAL TRUE)
    endif()
  endif()
endforeach()
find_package(VTK 9.1 QUIET COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle IOImage)
if(TARGET VTK::RenderingOpenGL2 AND TARGET VTK::RenderingFreeType AND TARGET VTK::IOImage)
  add_executable(cfPhantomRender3D cfPhantomRender3D.cxx)
  target_include_directories(cfPhantomRender3D PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
  target_link_libraries(cfPhantomRender3D PRIVATE CranioFacePhantom VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::RenderingFreeType VTK::InteractionStyle VTK::IOImage)
  vtk_module_autoinit(TARGETS cfPhantomRender3D
    MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle)
  set_target_properties(cfPhantomRender3D PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
