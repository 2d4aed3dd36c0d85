# cfSlicerXMLCheck: the rules of 3D Slicer's ModuleDescriptionParser, applied to every CLI's --xml by the
# tests that cf_add_slicer_cli_tests() (Applications/CLI/CranioFaceCLITesting.cmake) registers. Needs only
# expat, so it is built (and unit-tested) even when no CLI is.
find_package(EXPAT REQUIRED)
add_library(cfSlicerXMLChecker STATIC cfSlicerXMLChecker.cxx)
target_include_directories(cfSlicerXMLChecker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfSlicerXMLChecker PUBLIC EXPAT::EXPAT)

add_executable(cfSlicerXMLCheck cfSlicerXMLCheck.cxx)
# util: forkpty, for runs on a pseudo-terminal.
target_link_libraries(cfSlicerXMLCheck PRIVATE cfSlicerXMLChecker util)
set_target_properties(cfSlicerXMLCheck PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

add_executable(cfSlicerXMLCheckGTests cfSlicerXMLCheckGTest.cxx)
target_link_libraries(cfSlicerXMLCheckGTests PRIVATE cfSlicerXMLChecker GTest::gtest GTest::gtest_main)
set_target_properties(cfSlicerXMLCheckGTests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(cfSlicerXMLCheckGTests TEST_PREFIX "SlicerCLI." DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)

# build/bin as Slicer meets it (Slicer runs every program there with --xml): exactly the modules the project
# declares with cf_add_cli, each printing its description within 5 s. A new module is picked up by cf_add_cli.
get_property(_cf_modules GLOBAL PROPERTY CRANIOFACE_SLICER_MODULES)
if(_cf_modules)
  add_test(NAME CLI.ModulesFolder COMMAND cfSlicerXMLCheck --modules-folder ${PROJECT_BINARY_DIR}/bin ${_cf_modules})
  # The Slicer guide's module tables, generated from the same --xml (update-slicer-guide writes them).
  set(_cf_guide ${PROJECT_SOURCE_DIR}/Documentation/SlicerGuide.md)
  add_test(NAME Docs.SlicerGuideTables
    COMMAND cfSlicerXMLCheck --check-guide ${_cf_guide} ${PROJECT_BINARY_DIR}/bin ${_cf_modules})
  cf_test_timeout(_cf_timeout 120)
  set_tests_properties(CLI.ModulesFolder Docs.SlicerGuideTables PROPERTIES LABELS "CLI;SlicerCLI" TIMEOUT ${_cf_timeout}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
  add_custom_target(update-slicer-guide
    COMMAND cfSlicerXMLCheck --update-guide ${_cf_guide} ${PROJECT_BINARY_DIR}/bin ${_cf_modules}
    DEPENDS cfSlicerXMLCheck ${_cf_modules}
    COMMENT "Documentation/SlicerGuide.md: the module tables from each module's --xml" VERBATIM)
endif()
