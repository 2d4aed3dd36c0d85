// The name of one harness (CF_FUZZ_HARNESS, set per program by Testing/Fuzz/CMakeLists.txt); cfFuzzHarness.cxx
// reads it.
extern "C" const char cfFuzzHarnessName[] = CF_FUZZ_HARNESS;
