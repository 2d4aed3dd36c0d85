# The build-tree folder the tests run in and write to (CRANIOFACE_TEST_OUTPUT_DIR in the test programs).
set(CRANIOFACE_TEST_OUTPUT_DIR ${PROJECT_BINARY_DIR}/Testing/Temporary)

# Packages a module may link by target, and the find_package arguments CranioFaceConfig.cmake uses for each (ITK
# and VTK are named by module instead: ITK / VTK arguments below).
set(_cf_package_of_Eigen3::Eigen "Eigen3;3.3;NO_MODULE")
set(_cf_package_of_HDF5::HDF5 "HDF5;COMPONENTS;C")

# cf_add_module(<Name> [TEST_SUPPORT] [SOURCES src...]
#               [DEPENDS <Module>...] [PRIVATE_DEPENDS <Module>...]
#               [ITK <ITK module>...] [PRIVATE_ITK <ITK module>...]
#               [VTK <VTK module>...] [PRIVATE_VTK <VTK module>...]
#               [LIBRARIES <target>...] [PRIVATE_LIBRARIES <target>...] [BUILD_ONLY <target>...])
#   Defines the library CranioFace<Name> from Modules/<Name>/{include,src}, exports it as the package component
#   CranioFace::<Name> and installs its headers (.h and .hxx) under include/CranioFace. A module without sources is
#   an INTERFACE library.
#   The plain arguments are what the module's public headers include (linked PUBLIC); the PRIVATE_ ones what only
#   its sources include (linked PRIVATE: a static library's export keeps them as $<LINK_ONLY:...>, and the package
#   then finds them). ITK takes ITK module names (ITKCommon, ITKMesh, ...), VTK VTK module names without the VTK::
#   prefix (CommonCore, ...), LIBRARIES other package targets (Eigen3::Eigen, HDF5::HDF5). BUILD_ONLY: header-only
#   libraries the sources compile against (nlohmann_json): their include folders and definitions, never a link, so
#   they are not asked of the package's users.
#   TEST_SUPPORT: a static library for the tests and benchmarks of this build tree (Modules/TestSupport), neither
#   installed nor exported in the CMake package.
function(cf_add_module name)
  cmake_parse_arguments(M "TEST_SUPPORT" ""
    "SOURCES;DEPENDS;PRIVATE_DEPENDS;ITK;PRIVATE_ITK;VTK;PRIVATE_VTK;LIBRARIES;PRIVATE_LIBRARIES;BUILD_ONLY" ${ARGN})
  set(target CranioFace${name})
  foreach(scope IN ITEMS PUBLIC PRIVATE)
    set(prefix "")
    if(scope STREQUAL "PRIVATE")
      set(prefix PRIVATE_)
    endif()
    set(_libs_${scope} ${M_${prefix}LIBRARIES})
    foreach(d IN LISTS M_${prefix}DEPENDS)
      list(APPEND _libs_${scope} CranioFace${d})
    endforeach()
    if(M_${prefix}ITK)
      itk_module_config(_cf_itk ${M_${prefix}ITK})
      list(APPEND _libs_${scope} ${_cf_itk_LIBRARIES})
    endif()
    foreach(v IN LISTS M_${prefix}VTK)
      list(APPEND _libs_${scope} VTK::${v})
    endforeach()
  endforeach()

  if(M_SOURCES)
    if(M_TEST_SUPPORT)
      add_library(${target} STATIC ${M_SOURCES})
    else()
      add_library(${target} ${M_SOURCES})
      set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
    endif()
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/CranioFace>)
    target_link_libraries(${target} PUBLIC ${_libs_PUBLIC} PRIVATE ${_libs_PRIVATE})
    # Only the usage requirements, not a link: even a static library's export (install or build tree) then has no
    # trace of them.
    foreach(b IN LISTS M_BUILD_ONLY)
      target_include_directories(${target} PRIVATE $<TARGET_PROPERTY:${b},INTERFACE_INCLUDE_DIRECTORIES>)
      target_compile_definitions(${target} PRIVATE $<TARGET_PROPERTY:${b},INTERFACE_COMPILE_DEFINITIONS>)
    endforeach()
    get_target_property(_type ${target} TYPE)
    if(_type STREQUAL "SHARED_LIBRARY" AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND NOT CRANIOFACE_SANITIZE)
      # A shared module must resolve every symbol through what it declares: what a static build of it would export
      # as its link-only dependencies is then complete. Not in a sanitizer build: clang links the sanitizer runtime
      # into programs only, so a shared library leaves its __asan_/__ubsan_ symbols to the program.
      target_link_options(${target} PRIVATE LINKER:--no-undefined)
    endif()
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/CranioFace>)
    target_link_libraries(${target} INTERFACE ${_libs_PUBLIC})
    set(_type INTERFACE_LIBRARY)
  endif()
  add_library(CranioFace::${name} ALIAS ${target})
  if(M_TEST_SUPPORT)
    return()
  endif()

  # The package's table (CranioFaceModules.cmake, written by CranioFacePackage.cmake): what find_package must find
  # for this component. A shared library's private dependencies stay inside it; a static one's are link-only
  # dependencies of its users. Private CranioFace modules are needed either way (their library files, and their
  # targets for the linker's search path).
  set(_itk ${M_ITK})
  set(_vtk ${M_VTK})
  set(_packages ${M_LIBRARIES})
  if(_type STREQUAL "STATIC_LIBRARY")
    list(APPEND _itk ${M_PRIVATE_ITK})
    list(APPEND _vtk ${M_PRIVATE_VTK})
    list(APPEND _packages ${M_PRIVATE_LIBRARIES})
  endif()
  set(_package_names "")
  foreach(p IN LISTS _packages)
    if(NOT DEFINED _cf_package_of_${p})
      message(FATAL_ERROR "cf_add_module(${name}): no package known for ${p}; add it to CMake/CranioFaceModule.cmake")
    endif()
    list(GET _cf_package_of_${p} 0 _package_name)
    list(APPEND _package_names ${_package_name})
    set_property(GLOBAL PROPERTY CRANIOFACE_PACKAGE_${_package_name} "${_cf_package_of_${p}}")
  endforeach()
  set_property(GLOBAL PROPERTY CRANIOFACE_${name}_DEPENDS ${M_DEPENDS} ${M_PRIVATE_DEPENDS})
  set_property(GLOBAL PROPERTY CRANIOFACE_${name}_ITK ${_itk})
  set_property(GLOBAL PROPERTY CRANIOFACE_${name}_VTK ${_vtk})
  set_property(GLOBAL PROPERTY CRANIOFACE_${name}_PACKAGES ${_package_names})
  set_property(GLOBAL APPEND PROPERTY CRANIOFACE_COMPONENTS ${name})

  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT CranioFace${name}Targets
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/CranioFace
    FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
endfunction()

# cf_add_gtest(<Module> <TestName> SOURCES src... [LIBRARIES lib...] [PROPERTIES prop value...])
#   A GoogleTest program for a module; its tests are discovered when ctest runs (not at build time, which
#   would run every test program once more during the build). PROPERTIES are set on every discovered test
#   (e.g. FIXTURES_REQUIRED).
function(cf_add_gtest module name)
  if(NOT BUILD_TESTING)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBRARIES;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  # ITK and VTK as a whole, like the other programs of this build (the top-level CMakeLists.txt's link_libraries).
  target_link_libraries(${name} PRIVATE CranioFace${module} ${T_LIBRARIES} GTest::gtest GTest::gtest_main
    ${ITK_LIBRARIES} ${VTK_LIBRARIES})
  target_compile_definitions(${name} PRIVATE
    CRANIOFACE_DATA_DIR="${CRANIOFACE_DATA_DIR}"
    CRANIOFACE_TEST_OUTPUT_DIR="${CRANIOFACE_TEST_OUTPUT_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} TEST_PREFIX "${module}." DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CRANIOFACE_TEST_OUTPUT_DIR}
    PROPERTIES ENVIRONMENT "CRANIOFACE_BIN_DIR=${PROJECT_BINARY_DIR}/bin" ${T_PROPERTIES})
endfunction()
