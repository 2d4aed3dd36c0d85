# The CMake package from a downstream project's side (RunDownstream.cmake): find_package(CranioFace COMPONENTS
# Surface ShapeModel) against the install tree (installed into a scratch prefix) and the build tree, without TCLAP or
# nlohmann_json, loading only those components and their dependencies; an unknown component fails.
# Not in a sanitizer build: its libraries need the sanitizer runtimes that a downstream project's own compiler and
# flags do not link (the package of a release build is what downstream projects use).
if(CRANIOFACE_SANITIZE)
  message(STATUS "Package.FindPackageDownstream left out: a sanitizer build's libraries are not a package to consume")
  return()
endif()
add_test(NAME Package.FindPackageDownstream
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/Testing/Package
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/RunDownstream.cmake)
cf_test_timeout(_cf_timeout 600)
set_tests_properties(Package.FindPackageDownstream PROPERTIES TIMEOUT ${_cf_timeout} RUN_SERIAL TRUE)
