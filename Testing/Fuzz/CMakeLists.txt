# Fuzz harnesses (Documentation/Fuzzing.md): one program cfFuzz_<harness> per reader, all from cfFuzzHarness.cxx
# (compiled once) and the harness's name (cfFuzzHarnessName.cxx, compiled with CF_FUZZ_HARNESS).
# With CRANIOFACE_FUZZ (clang) they are libFuzzer programs (./cranioface fuzz); otherwise each has the replay main of
# cfFuzzReplay.cxx. Either way ctest runs every harness once over its checked-in regressions (Regressions/<harness>/,
# minimised inputs that crashed a reader once) and over the seeds cfFuzzSeeds writes.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/LongTests.cmake)

if(NOT TARGET CranioFacePipeline OR NOT TARGET CranioFacePrediction OR NOT TARGET cfShapeModelTestData)
  return()
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

add_library(cfFuzzData STATIC cfFuzzData.cxx)
target_include_directories(cfFuzzData PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfFuzzData PUBLIC CranioFacePipeline CranioFacePrediction cfShapeModelTestData
  CranioFaceTestSupport)
# The dicom seeds convert a slice to explicit VR with GDCM itself (the GDCM of ITK's GDCM IO).
target_include_directories(cfFuzzData PRIVATE ${ITKGDCM_INCLUDE_DIRS})
target_link_libraries(cfFuzzData PRIVATE ${ITKGDCM_LIBRARIES})

add_library(cfFuzzHarness STATIC cfFuzzHarness.cxx)
target_link_libraries(cfFuzzHarness PUBLIC cfFuzzData HDF5::HDF5)

add_executable(cfFuzzSeeds cfFuzzSeeds.cxx)
target_link_libraries(cfFuzzSeeds PRIVATE cfFuzzData)
set(_seeds ${PROJECT_BINARY_DIR}/fuzz-seeds)
add_test(NAME Fuzz.Seeds COMMAND cfFuzzSeeds ${_seeds})
set_tests_properties(Fuzz.Seeds PROPERTIES FIXTURES_SETUP CfFuzzSeeds)

# The names of cf::fuzz::HarnessNames() (cfFuzzData.cxx).
set(CRANIOFACE_FUZZ_HARNESSES vtk vtp stl ply obj mrkjson fcsv model calibration covariates transformh5 transformtfm
  templates cohortlist nrrd mha nii niigz dicom CACHE INTERNAL "The fuzz harnesses")
# Regressions/<harness>/ exists once it holds a finding: a new folder re-runs the configuration (CONFIGURE_DEPENDS).
file(GLOB _regressions LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Regressions/*)
foreach(_h IN LISTS CRANIOFACE_FUZZ_HARNESSES)
  if(CRANIOFACE_FUZZ)
    add_executable(cfFuzz_${_h} cfFuzzHarnessName.cxx)
    target_link_options(cfFuzz_${_h} PRIVATE -fsanitize=fuzzer)
    # libFuzzer's -runs=0: each input of the folders once, then exit (non-zero on a finding).
    set(_run -runs=0)
  else()
    add_executable(cfFuzz_${_h} cfFuzzHarnessName.cxx cfFuzzReplay.cxx)
    set(_run "")
  endif()
  target_compile_definitions(cfFuzz_${_h} PRIVATE CF_FUZZ_HARNESS="${_h}")
  target_link_libraries(cfFuzz_${_h} PRIVATE cfFuzzHarness)
  set(_inputs ${_seeds}/${_h})
  if(${CMAKE_CURRENT_SOURCE_DIR}/Regressions/${_h} IN_LIST _regressions)
    list(PREPEND _inputs ${CMAKE_CURRENT_SOURCE_DIR}/Regressions/${_h})
  endif()
  add_test(NAME Fuzz.${_h} COMMAND cfFuzz_${_h} ${_run} ${_inputs})
  # The suppressions of the libraries' own leaks (Testing/Sanitizers/lsan.supp) also when ctest runs without the
  # cranioface script's environment; harmless in a build without sanitizers.
  set_tests_properties(Fuzz.${_h} PROPERTIES FIXTURES_REQUIRED CfFuzzSeeds LABELS Fuzz
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/Testing/Sanitizers/lsan.supp:print_suppressions=0")
endforeach()
