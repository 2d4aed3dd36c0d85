# cmake -DCLI=<HeadPhantom> -DOUTPUT=<folder> -P MakeTemplates.cmake
# Writes the generic phantom templates into OUTPUT unless a complete set is there already (the CLI writes
# the folder atomically, so template.json present means complete).
if(EXISTS ${OUTPUT}/template.json)
  message(STATUS "templates present: ${OUTPUT}")
  return()
endif()
get_filename_component(_parent ${OUTPUT} DIRECTORY)
file(MAKE_DIRECTORY ${_parent})
execute_process(COMMAND ${CLI} --quiet --template ${OUTPUT} RESULT_VARIABLE _rc ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "HeadPhantom --template ${OUTPUT} failed (${_rc}): ${_err}")
endif()
message(STATUS "templates written: ${OUTPUT}")
