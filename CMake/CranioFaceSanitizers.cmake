# Sanitizer and fuzzing builds (Documentation/Fuzzing.md). Included before the modules, so that every library, test
# and program of the build is compiled the same way.
#   CRANIOFACE_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer, gcc or clang: the first report stops the
#                        program (-fno-sanitize-recover; pointer-overflow through halt_on_error), so a test fails on it.
#   CRANIOFACE_FUZZ      clang only, implies CRANIOFACE_SANITIZE: the code is also compiled with libFuzzer's coverage
#                        (-fsanitize=fuzzer-no-link) and Testing/Fuzz links its harnesses with -fsanitize=fuzzer. The
#                        same build runs the sanitizer suite, so CI configures and compiles once for both.
# Debian's ITK 5.2 headers know gcc only (itk_compiler_detection.h stops with "Unsupported compiler" under clang):
# every C++ file of a clang build first includes a copy that takes clang for the gcc whose features it has.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  find_file(_cf_itk_detection itk_compiler_detection.h PATHS ${ITK_INCLUDE_DIRS} NO_DEFAULT_PATH)
  get_filename_component(_cf_itk_include "${_cf_itk_detection}" DIRECTORY)
  file(READ "${_cf_itk_detection}" _cf_text)
  if(_cf_text MATCHES "error Unsupported compiler" AND NOT _cf_text MATCHES "ITK_COMPILER_IS_Clang\n#    include")
    set(_cf_dir ${PROJECT_BINARY_DIR}/ITKClangCompat)
    file(READ "${_cf_itk_include}/compilers/ITK_COMPILER_INFO_GNU_CXX.h" _cf_info)
    # clang 14 reports itself as gcc 4.2; it has everything gcc 12 has that ITK asks about.
    string(REPLACE "(__GNUC__ * 100 + __GNUC_MINOR__)" "1200" _cf_info "${_cf_info}")
    # Written only when different: every C++ file includes them, and a new time stamp would rebuild everything.
    file(WRITE ${_cf_dir}/ITK_COMPILER_INFO_Clang_CXX.h.new "${_cf_info}")
    file(COPY_FILE ${_cf_dir}/ITK_COMPILER_INFO_Clang_CXX.h.new ${_cf_dir}/ITK_COMPILER_INFO_Clang_CXX.h ONLY_IF_DIFFERENT)
    string(REPLACE "#  if ITK_COMPILER_IS_GNU\n\n#    include \"compilers/ITK_COMPILER_INFO_GNU_CXX.h\""
      "#  if ITK_COMPILER_IS_Clang\n#    include \"${_cf_dir}/ITK_COMPILER_INFO_Clang_CXX.h\"\n#  elif ITK_COMPILER_IS_GNU\n#    include \"${_cf_itk_include}/compilers/ITK_COMPILER_INFO_GNU_CXX.h\""
      _cf_text "${_cf_text}")
    file(WRITE ${_cf_dir}/itk_compiler_detection.h.new "${_cf_text}")
    file(COPY_FILE ${_cf_dir}/itk_compiler_detection.h.new ${_cf_dir}/itk_compiler_detection.h ONLY_IF_DIFFERENT)
    add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:SHELL:-include ${_cf_dir}/itk_compiler_detection.h>")
  endif()
endif()

option(CRANIOFACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CRANIOFACE_FUZZ "Build the libFuzzer harnesses of Testing/Fuzz (clang; implies CRANIOFACE_SANITIZE)" OFF)

if(CRANIOFACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CRANIOFACE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
      "-DCMAKE_C_COMPILER=clang, or use ./cranioface fuzz")
  endif()
  set(CRANIOFACE_SANITIZE ON CACHE BOOL "Build with AddressSanitizer and UndefinedBehaviorSanitizer" FORCE)
endif()

if(CRANIOFACE_SANITIZE)
  # pointer-overflow alone is recoverable, so that Testing/Sanitizers/ubsan.supp can suppress it in ITK's headers;
  # halt_on_error=1 (the driver's UBSAN_OPTIONS) still stops at any report it does not suppress.
  set(_cf_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fsanitize-recover=pointer-overflow)
  # -O1 after the build type's -O3 (compile options come last): the stacks in the reports stay readable. Line
  # tables only: a full -g build of ITK/VTK-heavy code is several times larger, and reports need lines only.
  add_compile_options(${_cf_sanitizers} -fno-omit-frame-pointer -O1)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-gline-tables-only)
  else()
    add_compile_options(-g1)
  endif()
  add_link_options(${_cf_sanitizers})
  if(CRANIOFACE_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

# Test time limits (TIMEOUT) scale with the build: under ASan + UBSan at -O1 the suite runs several times slower
# (Documentation/Fuzzing.md). cf_test_timeout(<variable> <seconds>) sets <variable> to the limit for this build.
if(CRANIOFACE_SANITIZE)
  set(CRANIOFACE_TEST_TIMEOUT_SCALE 6)
  # and the limit of the tests that set none (CTest's default 1500 s), read by include(CTest) after this file
  math(EXPR _cf_default "1500 * ${CRANIOFACE_TEST_TIMEOUT_SCALE}")
  set(DART_TESTING_TIMEOUT ${_cf_default} CACHE STRING "Maximum time allowed before CTest will kill the test." FORCE)
else()
  set(CRANIOFACE_TEST_TIMEOUT_SCALE 1)
endif()
function(cf_test_timeout variable seconds)
  math(EXPR _cf_t "${seconds} * ${CRANIOFACE_TEST_TIMEOUT_SCALE}")
  set(${variable} ${_cf_t} PARENT_SCOPE)
endfunction()
