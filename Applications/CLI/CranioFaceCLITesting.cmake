# Functions for the CLI folders Applications/<Name>/ (included from Applications/CLI/CMakeLists.txt, so they
# exist before those folders are added).
#
#   cf_add_cli(<Name> SOURCES src... [LIBRARIES lib...] [NO_INSTALL])
#     The executable <Name> in build/bin, linked to CranioFaceCLI and the given libraries, installed to bin/
#     and to lib/CranioFace/cli-modules/ (the folder to add to Slicer's module paths), with the tests of
#     cf_add_slicer_cli_tests(<Name>); listed in the global property CRANIOFACE_SLICER_MODULES. Skipped (with a status message) when a CranioFace<Module> library it
#     names is not part of this build.
#
#   cf_add_slicer_cli_tests(<target>)
#     ctest tests <target>.SlicerXML (`<target> --xml` exits 0 within 5 s, writes nothing to stderr and its
#     output passes cfSlicerXMLCheck, the rules of Slicer's ModuleDescriptionParser) and <target>.Help
#     (`<target> --help` exits 0 and prints a usage).
#
#   cf_add_slicer_cli_invocation_test(<target> <TestName> [WORKING_DIRECTORY dir] [ARGS name=value...])
#     Runs <target> the way Slicer does from the assignments (flagged values as `--longflag value` in the
#     order of the XML, booleans as the bare flag when true, then positional values in index order, plus
#     `--returnparameterfile FILE` when the module has return parameters) and checks: exit 0, progress tags
#     well formed (every filter-start ended, fractions in [0, 1]), every line of the return parameter file
#     `name = value` for a declared return parameter, every declared return parameter present;
#     <filter-progress> never going back (one bar for the whole run).
#
#   cf_add_slicer_cli_terminal_test(<target> <TestName> [WORKING_DIRECTORY dir] [ARGS name=value...])
#     The same command line run on a pseudo-terminal: progress must come as one line rewritten in place ('\r',
#     percents never going back, reaching 100 %, a final newline) and no Slicer tags.

set(CRANIOFACE_CLI_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/CranioFace/cli-modules CACHE INTERNAL
  "Install folder of the Slicer CLI modules, relative to the prefix")

function(cf_add_slicer_cli_tests target)
  if(NOT BUILD_TESTING OR NOT TARGET ${target}) # no target: cf_add_cli skipped it
    return()
  endif()
  add_test(NAME ${target}.SlicerXML
    COMMAND cfSlicerXMLCheck --run $<TARGET_FILE:${target}>
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
  add_test(NAME ${target}.Help
    COMMAND cfSlicerXMLCheck --help-of $<TARGET_FILE:${target}>
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
  cf_test_timeout(_cf_timeout 30)
  set_tests_properties(${target}.SlicerXML ${target}.Help PROPERTIES LABELS "CLI;SlicerCLI" TIMEOUT ${_cf_timeout})
endfunction()

# A test running cfSlicerXMLCheck <mode> on the target with the Slicer command line built from name=value ARGS.
function(_cf_add_slicer_cli_run_test mode target test_name)
  if(NOT BUILD_TESTING OR NOT TARGET ${target}) # no target: cf_add_cli skipped it
    return()
  endif()
  cmake_parse_arguments(I "" "WORKING_DIRECTORY" "ARGS" ${ARGN})
  if(NOT I_WORKING_DIRECTORY)
    set(I_WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/Testing/Temporary)
  endif()
  add_test(NAME ${target}.${test_name}
    COMMAND cfSlicerXMLCheck ${mode} $<TARGET_FILE:${target}> ${I_ARGS}
    WORKING_DIRECTORY ${I_WORKING_DIRECTORY})
  cf_test_timeout(_cf_timeout 600)
  set_tests_properties(${target}.${test_name} PROPERTIES LABELS "CLI;SlicerCLI" TIMEOUT ${_cf_timeout})
endfunction()

function(cf_add_slicer_cli_invocation_test target test_name)
  _cf_add_slicer_cli_run_test(--invoke ${target} ${test_name} ${ARGN})
endfunction()

function(cf_add_slicer_cli_terminal_test target test_name)
  _cf_add_slicer_cli_run_test(--terminal-progress ${target} ${test_name} ${ARGN})
endfunction()

function(cf_add_cli name)
  cmake_parse_arguments(C "NO_INSTALL" "" "SOURCES;LIBRARIES" ${ARGN})
  # A CLI whose CranioFace modules are not in this build (CRANIOFACE_MODULES) is skipped, not broken: the
  # modules are all added before Applications/, so their targets exist by now if they exist at all.
  foreach(_lib IN LISTS C_LIBRARIES)
    if(_lib MATCHES "^CranioFace[A-Za-z]+$" AND NOT TARGET ${_lib})
      message(STATUS "CLI ${name} skipped: ${_lib} is not part of this build")
      return()
    endif()
  endforeach()
  if(name MATCHES "\\.")
    message(FATAL_ERROR "cf_add_cli(${name}): Slicer skips module executables whose name contains '.'")
  endif()
  add_executable(${name} ${C_SOURCES})
  target_link_libraries(${name} PRIVATE CranioFaceCLI ${C_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
    # One RPATH serves both install places: bin/ -> ../lib, lib/CranioFace/cli-modules/ -> ../..
    INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")
  if(NOT C_NO_INSTALL)
    # The Slicer modules the project declares: the test CLI.ModulesFolder checks build/bin holds these and no other.
    set_property(GLOBAL APPEND PROPERTY CRANIOFACE_SLICER_MODULES ${name})
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(TARGETS ${name} RUNTIME DESTINATION ${CRANIOFACE_CLI_MODULE_DIR})
  endif()
  cf_add_slicer_cli_tests(${name})
endfunction()
