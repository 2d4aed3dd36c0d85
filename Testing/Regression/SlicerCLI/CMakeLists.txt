# cfSlicerXMLCheck: the rules of 3D Slicer's ModuleDescriptionParser, applied to every CLI's --xml by the
# tests that cf_add_slicer_cli_tests() (Applications/CLI/CranioFaceCLITesting.cmake) registers. Needs only
# expat, so it is built (and unit-tested) even when no CLI is.
find_package(EXPAT REQUIRED)
add_library(cfSlicerXMLChecker STATIC cfSlicerXMLChecker.cxx)
target_include_directories(cfSlicerXMLChecker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfSlicerXMLChecker PUBLIC EXPAT::EXPAT)

add_executable(cfSlicerXMLCheck cfSlicerXMLCheck.cxx)
target_link_libraries(cfSlicerXMLCheck PRIVATE cfSlicerXMLChecker)
set_target_properties(cfSlicerXMLCheck PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

add_executable(cfSlicerXMLCheckGTests cfSlicerXMLCheckGTest.cxx)
target_link_libraries(cfSlicerXMLCheckGTests PRIVATE cfSlicerXMLChecker GTest::gtest GTest::gtest_main)
set_target_properties(cfSlicerXMLCheckGTests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
gtest_discover_tests(cfSlicerXMLCheckGTests TEST_PREFIX "SlicerCLI." DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
