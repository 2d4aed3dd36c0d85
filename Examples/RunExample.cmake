# cmake -DPROGRAM=<exe> -DARGS=<list> -DEXPECT=<list of regexes> -DWORKING_DIRECTORY=<dir> -P RunExample.cmake
# Runs an example program; fails unless it exits 0 and its standard output matches every EXPECT regex.
# (ctest's PASS_REGULAR_EXPRESSION alone would ignore the exit status.)
file(MAKE_DIRECTORY ${WORKING_DIRECTORY})
execute_process(COMMAND ${PROGRAM} ${ARGS} WORKING_DIRECTORY ${WORKING_DIRECTORY}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} exited with ${rc}: ${err}")
endif()
foreach(_re IN LISTS EXPECT)
  if(NOT out MATCHES "${_re}")
    message(FATAL_ERROR "${PROGRAM}: output does not match \"${_re}\"")
  endif()
endforeach()
message(STATUS "passed: exit 0 and every expected line printed")
