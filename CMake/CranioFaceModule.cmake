# The build-tree folder the tests run in and write to (CRANIOFACE_TEST_OUTPUT_DIR in the test programs).
set(CRANIOFACE_TEST_OUTPUT_DIR ${PROJECT_BINARY_DIR}/Testing/Temporary)

# cf_add_module(<Name> [TEST_SUPPORT] [SOURCES src...] [DEPENDS <OtherModule>...] [LIBRARIES <target>...])
#   Defines the library CranioFace<Name> from Modules/<Name>/{include,src}, exports it and installs its
#   headers (.h and .hxx) under include/CranioFace. A module without sources is an INTERFACE library.
#   TEST_SUPPORT: a static library for the tests and benchmarks of this build tree (Modules/TestSupport), neither
#   installed nor exported in the CMake package.
function(cf_add_module name)
  cmake_parse_arguments(M "TEST_SUPPORT" "" "SOURCES;DEPENDS;LIBRARIES" ${ARGN})
  set(target CranioFace${name})
  set(deps "")
  foreach(d IN LISTS M_DEPENDS)
    list(APPEND deps CranioFace${d})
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
    target_link_libraries(${target} PUBLIC ${deps} ${M_LIBRARIES})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/CranioFace>)
    target_link_libraries(${target} INTERFACE ${deps} ${M_LIBRARIES})
  endif()
  add_library(CranioFace::${name} ALIAS ${target})
  if(M_TEST_SUPPORT)
    return()
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT CranioFaceTargets
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/CranioFace
    FILES_MATCHING PATTERN "*.h" PATTERN "*.hxx")
  set_property(GLOBAL APPEND PROPERTY CRANIOFACE_MODULE_TARGETS ${target})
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
  target_link_libraries(${name} PRIVATE CranioFace${module} ${T_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CRANIOFACE_DATA_DIR="${CRANIOFACE_DATA_DIR}"
    CRANIOFACE_TEST_OUTPUT_DIR="${CRANIOFACE_TEST_OUTPUT_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} TEST_PREFIX "${module}." DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CRANIOFACE_TEST_OUTPUT_DIR}
    PROPERTIES ENVIRONMENT "CRANIOFACE_BIN_DIR=${PROJECT_BINARY_DIR}/bin" ${T_PROPERTIES})
endfunction()
