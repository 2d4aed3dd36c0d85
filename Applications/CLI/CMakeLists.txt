# CranioFaceCLI: the library every CranioFace CLI is built on (one declaration -> TCLAP parser and Slicer XML,
# Slicer flags, progress tags, return parameters, all-or-nothing outputs). See README.md. Core and IO are public
# though its headers include neither: every program built on it reads and writes its files through them.
cf_add_module(CLI
  SOURCES
    src/cfCLIParameterDescription.cxx
    src/cfCLIModuleDescription.cxx
    src/cfCLIContext.cxx
    src/cfCLIProgressPrinter.cxx
    src/cfCLIRun.cxx
    src/cfCLIOutputWindow.cxx
    src/cfCLIUtilities.cxx
    src/cfCLITemporaryRegistry.cxx
  DEPENDS Core IO
  PRIVATE_ITK ITKCommon)
# TCLAP is header-only and used only inside the library, so CLIs do not need its include path.
target_include_directories(CranioFaceCLI PRIVATE ${TCLAP_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/src)

# cf_add_cli() and cf_add_slicer_cli_tests() for the CLI folders added after this one.
include(${CMAKE_CURRENT_SOURCE_DIR}/CranioFaceCLITesting.cmake)

if(BUILD_TESTING)
  add_subdirectory(test)
endif()
