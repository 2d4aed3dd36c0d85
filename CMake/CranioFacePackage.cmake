# Install the exported targets and a CranioFaceConfig.cmake so that find_package(CranioFace) works.
include(CMakePackageConfigHelpers)
set(CRANIOFACE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/CranioFace)
install(EXPORT CranioFaceTargets NAMESPACE CranioFace:: DESTINATION ${CRANIOFACE_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/CMake/CranioFaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/CranioFaceConfig.cmake INSTALL_DESTINATION ${CRANIOFACE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/CranioFaceConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/CranioFaceConfig.cmake ${PROJECT_BINARY_DIR}/CranioFaceConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/CMake/CranioFaceDependencies.cmake DESTINATION ${CRANIOFACE_INSTALL_CMAKEDIR})
