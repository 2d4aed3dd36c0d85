# Regression tests of BuildCraniofacialTemplates on the Pipeline tests' HeadPhantom cohort (seed 1, 1.5 mm,
# Testing/Regression/Pipeline/MakePipelineCohort.cmake): templates from subject 0's CT and from its meshes, the
# CT-built templates used by FitCraniofacialCohort on subjects 1 and 2 against their ground truth, bad input, and a
# run as Slicer makes it.
if(NOT TARGET BuildCraniofacialTemplates OR NOT TARGET FitCraniofacialCohort OR NOT TARGET HeadPhantom
    OR NOT BUILD_TESTING)
  return()
endif()
set(_data ${PROJECT_BINARY_DIR}/Testing/Temporary/PipelineCLI)
set(_templates ${PROJECT_BINARY_DIR}/share/CranioFace/templates)
set(_slicer ${PROJECT_BINARY_DIR}/Testing/Temporary/TemplatesSlicerRun)

cf_test_timeout(_cf_timeout 600)
cf_add_gtest(Pipeline cfBuildCraniofacialTemplatesCLIGTests SOURCES cfBuildCraniofacialTemplatesCLIGTest.cxx
  LIBRARIES nlohmann_json::nlohmann_json CranioFaceTestSupport
  PROPERTIES FIXTURES_REQUIRED PipelineCohort LABELS CLI TIMEOUT ${_cf_timeout})
target_compile_definitions(cfBuildCraniofacialTemplatesCLIGTests PRIVATE CF_PIPELINE_DATA="${_data}"
  CF_TEMPLATES="${_templates}" CF_BUILD_TEMPLATES_CLI="$<TARGET_FILE:BuildCraniofacialTemplates>"
  CF_FIT_COHORT_CLI="$<TARGET_FILE:FitCraniofacialCohort>")
target_include_directories(cfBuildCraniofacialTemplatesCLIGTests PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Regression)
add_dependencies(cfBuildCraniofacialTemplatesCLIGTests BuildCraniofacialTemplates FitCraniofacialCohort HeadPhantom)

# As Slicer runs it, into a folder emptied first (the output folder must be new or empty).
add_test(NAME BuildCraniofacialTemplates.SlicerRunSetup COMMAND ${CMAKE_COMMAND} -E rm -rf ${_slicer})
set_tests_properties(BuildCraniofacialTemplates.SlicerRunSetup PROPERTIES FIXTURES_SETUP TemplatesSlicerRun)
cf_add_slicer_cli_invocation_test(BuildCraniofacialTemplates SlicerRun
  ARGS outputDirectory=${_slicer} craniumMesh=${_data}/cohort/subject_00000/cranium.vtk
    mandibleMesh=${_data}/cohort/subject_00000/mandible.vtk skinMesh=${_data}/cohort/subject_00000/skin.vtk
    templateDirectory=${_templates} threads=2)
set_tests_properties(BuildCraniofacialTemplates.SlicerRun PROPERTIES
  FIXTURES_REQUIRED "PipelineCohort;PhantomTemplates;TemplatesSlicerRun")
