# Regression tests of the TemplateMeshRegistration CLI: real fits with asserted accuracy and conventions, a run the
# way 3D Slicer invokes it, and bad input (one line on stderr, non-zero exit, no output file).
if(TARGET TemplateMeshRegistration AND TARGET CranioFaceRegistration AND TARGET CranioFaceIO)
  # The inputs (a small template, a subject deformed by a known map, landmarks, bad files).
  add_executable(cfRegistrationTestData cfRegistrationTestData.cxx)
  target_link_libraries(cfRegistrationTestData PRIVATE CranioFaceIO)
  set_target_properties(cfRegistrationTestData PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

  cf_add_gtest(Registration cfTemplateMeshRegistrationRegressionGTests
    SOURCES cfTemplateMeshRegistrationRegressionGTest.cxx
    LIBRARIES CranioFaceIO)
  if(TARGET cfTemplateMeshRegistrationRegressionGTests)
    target_compile_definitions(cfTemplateMeshRegistrationRegressionGTests PRIVATE
      CRANIOFACE_REGISTRATION_CLI="$<TARGET_FILE:TemplateMeshRegistration>")
    add_dependencies(cfTemplateMeshRegistrationRegressionGTests TemplateMeshRegistration)
  endif()

  if(BUILD_TESTING)
    # Slicer's way: flagged values as --longflag value, then positional ones, then --returnparameterfile.
    set(_dir ${PROJECT_BINARY_DIR}/Testing/Temporary/TemplateMeshRegistration/slicer)
    add_test(NAME TemplateMeshRegistration.WriteTestData COMMAND cfRegistrationTestData ${_dir})
    set_tests_properties(TemplateMeshRegistration.WriteTestData PROPERTIES FIXTURES_SETUP RegistrationTestData)
    cf_add_slicer_cli_invocation_test(TemplateMeshRegistration SlicerRun WORKING_DIRECTORY ${_dir}
      ARGS templateMesh=template.vtk subjectMesh=subject.vtp templateLandmarks=template.mrk.json
           subjectLandmarks=subject.fcsv fittedMesh=fitted.vtp outputTransform=fit.h5 displacementField=field.nrrd)
    set_tests_properties(TemplateMeshRegistration.SlicerRun PROPERTIES FIXTURES_REQUIRED RegistrationTestData)
  endif()
endif()
