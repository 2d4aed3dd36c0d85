# Cross-module regression tests (Testing/Regression/<Area>/) and Google Benchmark programs
# (Testing/Benchmarks/<Area>/). Each area folder is added when it exists; an area whose module is not part of
# this build guards itself with if(TARGET ...).

# cf_add_folders_below(<folder>): adds every folder below <folder> that has a CMakeLists.txt.
function(cf_add_folders_below folder)
  file(GLOB _dirs LIST_DIRECTORIES true ${folder}/*)
  foreach(_d IN LISTS _dirs)
    if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
      add_subdirectory(${_d})
    endif()
  endforeach()
endfunction()

# VTK's rendering is for the picture programs only (below). Its imported targets were defined at the top level, where
# their link interface (X11::X11, GLEW::GLEW, ...) is looked up: find those once here and make them global.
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

# cf_add_picture_program(<name> SOURCES src... [LIBRARIES lib...]): a program that draws pictures off screen with
# Regression/Common/cfOffscreenRendering.h (not a test), in its folder's CMAKE_RUNTIME_OUTPUT_DIRECTORY (build/tools,
# build/studies for the studies; never build/bin, which holds the Slicer modules only). The caller has found VTK's RenderingOpenGL2,
# RenderingFreeType, InteractionStyle and IOImage.
function(cf_add_picture_program name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${P_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression/Common)
  target_link_libraries(${name} PRIVATE ${P_LIBRARIES} VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::RenderingFreeType VTK::InteractionStyle VTK::IOImage)
  vtk_module_autoinit(TARGETS ${name} MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle)
endfunction()

if(BUILD_TESTING)
  file(MAKE_DIRECTORY ${CRANIOFACE_TEST_OUTPUT_DIR})
  cf_add_folders_below(${CMAKE_CURRENT_SOURCE_DIR}/Regression)
endif()

# The sanitizer build (./cranioface sanitize) leaves the studies out: they are not tests.
option(CRANIOFACE_BUILD_STUDIES "Build the study programs of Testing/Studies" ON)
if(CRANIOFACE_BUILD_STUDIES)
  add_subdirectory(Studies)
endif()
add_subdirectory(Tools)

if(CRANIOFACE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    # cf_add_benchmark(<name> SOURCES ... LIBRARIES ...): a program in build/benchmarks/, run by
    # `./cranioface bench`; never part of ctest (timings belong in benchmarks, not tests).
    function(cf_add_benchmark name)
      cmake_parse_arguments(B "" "" "SOURCES;LIBRARIES" ${ARGN})
      add_executable(${name} ${B_SOURCES})
      target_link_libraries(${name} PRIVATE ${B_LIBRARIES} benchmark::benchmark)
      target_compile_definitions(${name} PRIVATE CRANIOFACE_DATA_DIR="${CRANIOFACE_DATA_DIR}")
      set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
    endfunction()
    cf_add_folders_below(${CMAKE_CURRENT_SOURCE_DIR}/Benchmarks)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built (./cranioface setup installs it)")
  endif()
endif()

# Fuzz harnesses and their replay tests (Documentation/Fuzzing.md); last, since it labels the tests of the folders
# above (Testing/Fuzz/LongTests.cmake).
if(BUILD_TESTING)
  add_subdirectory(Fuzz)
endif()
