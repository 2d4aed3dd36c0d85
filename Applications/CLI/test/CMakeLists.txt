# The fixture CLI: a real program built with cf_add_cli (so the function itself is tested), kept out of bin/
# and of the install tree.
cf_add_cli(cfCLITestMeshCopy SOURCES cfCLITestMeshCopy.cxx NO_INSTALL)
set_target_properties(cfCLITestMeshCopy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
cf_add_slicer_cli_invocation_test(cfCLITestMeshCopy SlicerInvocation
  ARGS outputMesh=cfCLITestMeshCopy-slicer.vtp scale=2 mode=centre failAfterWriting=false seed=1,2,3)

cf_add_gtest(CLI cfCLIGTests
  SOURCES cfCLIModuleDescriptionGTest.cxx cfCLIRunGTest.cxx cfCLIFixtureGTest.cxx)
target_compile_definitions(cfCLIGTests PRIVATE
  CF_CLI_FIXTURE="$<TARGET_FILE:cfCLITestMeshCopy>")
add_dependencies(cfCLIGTests cfCLITestMeshCopy)
target_link_libraries(cfCLIGTests PRIVATE cfSlicerXMLChecker)
