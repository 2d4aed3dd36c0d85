# Installs this build into a scratch prefix and builds a tiny downstream project against it with
# find_package(CranioFace): proves the exported package is complete and relocatable.
add_test(NAME Package.FindPackageDownstream
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/Downstream
    -DWORK_DIR=${PROJECT_BINARY_DIR}/Testing/Package
    -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/RunDownstream.cmake)
set_tests_properties(Package.FindPackageDownstream PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
