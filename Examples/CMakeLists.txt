# Example programs, each run by ctest with the label Examples; see Documentation/CppGuide.md. They are built into
# build/examples/, not build/bin/: users add build/bin to 3D Slicer's module paths, and Slicer would run every
# program there with --xml. An example whose CranioFace modules are not in CRANIOFACE_MODULES is skipped.
#
#   cf_add_example(<name> LIBRARIES CranioFace<Module>... [ARGS arg...] EXPECT regex...)
#     The program <name> from <name>.cxx, linked to the module libraries, and the test Examples.<name>:
#     RunExample.cmake runs it (in build/Testing/Temporary/Examples) and passes when it exits 0 and its
#     output matches every EXPECT regular expression.

# The canonical phantom meshes are cached where the Phantom.Templates test (fixture PhantomTemplates,
# Modules/Phantom/CMakeLists.txt) builds them, so the examples load them from the cache.
set(_cf_example_cache ${PROJECT_BINARY_DIR}/Testing/Temporary/phantom-cache)

function(cf_add_example name)
  cmake_parse_arguments(E "" "" "LIBRARIES;ARGS;EXPECT" ${ARGN})
  foreach(_lib IN LISTS E_LIBRARIES)
    if(NOT TARGET ${_lib})
      message(STATUS "Example ${name} skipped: ${_lib} is not part of this build")
      return()
    endif()
  endforeach()
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE ${E_LIBRARIES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
  if(BUILD_TESTING)
    add_test(NAME Examples.${name}
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${name}> "-DARGS=${E_ARGS}" "-DEXPECT=${E_EXPECT}"
        -DWORKING_DIRECTORY=${PROJECT_BINARY_DIR}/Testing/Temporary/Examples
        -P ${CMAKE_CURRENT_SOURCE_DIR}/RunExample.cmake)
    cf_test_timeout(_cf_timeout 120)
    set_tests_properties(Examples.${name} PROPERTIES
      LABELS Examples
      ENVIRONMENT "CRANIOFACE_PHANTOM_CACHE_DIR=${_cf_example_cache}"
      FIXTURES_REQUIRED PhantomTemplates
      TIMEOUT ${_cf_timeout})
  endif()
endfunction()

# a. CT -> cranium, mandible and skin meshes (phantom CT made in-process; checked against its ground truth).
cf_add_example(cfExampleCTToSurfaces
  LIBRARIES CranioFaceSurface CranioFacePhantom CranioFaceIO
  ARGS - ct-to-surfaces
  EXPECT "cranium: [1-9][0-9]* vertices" "mandible: [1-9][0-9]* vertices" "skin: [1-9][0-9]* vertices"
    "cranium: distance from the ground truth: median [0-9.]+ mm .*PASS"
    "mandible: distance from the ground truth: median [0-9.]+ mm .*PASS"
    "skin: distance from the ground truth: median [0-9.]+ mm .*PASS")

# a on a real CT, VTK's headsq (uncalibrated, 64 x 64 x 93 voxels: automatic thresholds, no separable mandible).
if(TEST Examples.cfExampleCTToSurfaces)
  if(CRANIOFACE_DATA_DIR AND EXISTS ${CRANIOFACE_DATA_DIR}/headsq/headsq.nhdr)
    add_test(NAME Examples.cfExampleCTToSurfaces.headsq
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:cfExampleCTToSurfaces>
        "-DARGS=${CRANIOFACE_DATA_DIR}/headsq/headsq.nhdr;headsq-surfaces"
        "-DEXPECT=cranium: [1-9][0-9]* vertices;skin: [1-9][0-9]* vertices"
        -DWORKING_DIRECTORY=${PROJECT_BINARY_DIR}/Testing/Temporary/Examples
        -P ${CMAKE_CURRENT_SOURCE_DIR}/RunExample.cmake)
    cf_test_timeout(_cf_timeout 120)
    set_tests_properties(Examples.cfExampleCTToSurfaces.headsq PROPERTIES LABELS Examples TIMEOUT ${_cf_timeout})
  else()
    message(STATUS "Examples.cfExampleCTToSurfaces.headsq skipped: no headsq/headsq.nhdr in CRANIOFACE_DATA_DIR")
  endif()
endif()

# b. Face template -> a subject's skin with paired landmarks; correspondence error against the ground truth.
cf_add_example(cfExampleTemplateFitting
  LIBRARIES CranioFaceRegistration CranioFacePhantom
  EXPECT "landmark pairs: [1-9][0-9]*" "fit: mean distance [0-9.]+ mm, max distance [0-9.]+ mm"
    "correspondence error: [0-9.]+ mm before the fit, [0-9.]+ mm after")

# c. Cohort -> Procrustes -> PCA -> face prediction, then a lazy re-update after one parameter change.
cf_add_example(cfExamplePipelineLazyUpdate
  LIBRARIES CranioFacePrediction CranioFacePhantom
  EXPECT "predicted face of subject 12: mean error [0-9.]+ mm"
    "executions after the first Update: Procrustes 1, estimator 1, reconstructor 1"
    "executions after a second Update: Procrustes 1, estimator 1, reconstructor 1"
    "executions after changing the retained variance: Procrustes 1, estimator 2, reconstructor 2")
