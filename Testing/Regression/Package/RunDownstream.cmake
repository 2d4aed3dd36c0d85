# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DLIBDIR=lib [-DCMAKE_BUILD_TYPE=...] [-DLAUNCHER=ccache]
#   -P RunDownstream.cmake
# The downstream project (Downstream/) against the install tree and the build tree, with TCLAP and nlohmann_json
# made unfindable; in the install tree, the components it does not need are deleted first. Then a project asking
# for an unknown component must fail to configure.
cmake_minimum_required(VERSION 3.18) # IN_LIST
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/install)
# Surface links Registration (privately), and both link Core.
set(expected_components "Core;Registration;Surface;ShapeModel")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

# downstream(<name> <CranioFace_DIR>): configures, builds and runs the downstream project in WORK_DIR/<name>.
function(downstream name dir)
  set(build ${WORK_DIR}/${name})
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/Downstream -B ${build} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER} -DCranioFace_DIR=${dir}
    -DCMAKE_DISABLE_FIND_PACKAGE_TCLAP=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)
  if(NOT out MATCHES "CranioFace components: ([^\n]*)\n" OR NOT CMAKE_MATCH_1 STREQUAL expected_components)
    message(FATAL_ERROR "${name}: the package loaded '${CMAKE_MATCH_1}', expected '${expected_components}'")
  endif()
  if(NOT out MATCHES "CranioFace ITK modules: ([^\n]*)\n" OR CMAKE_MATCH_1 MATCHES "ITKTestKernel|ITKIO")
    message(FATAL_ERROR "${name}: the package asked ITK for '${CMAKE_MATCH_1}' (no test or IO module expected)")
  endif()
  file(STRINGS ${build}/CMakeCache.txt found REGEX "^(TCLAP|nlohmann_json)[A-Za-z_]*:")
  if(found)
    message(FATAL_ERROR "${name}: the package looked for ${found}")
  endif()
  run(${CMAKE_COMMAND} --build ${build})
  run(${build}/downstream)
  if(NOT out MATCHES "mode 0 explains")
    message(FATAL_ERROR "${name}: unexpected output: ${out}")
  endif()
  message(STATUS "${name}: ${out}")
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
set(cmakedir ${prefix}/${LIBDIR}/cmake/CranioFace)
include(${cmakedir}/CranioFaceModules.cmake)
foreach(c IN LISTS CranioFace_COMPONENTS)
  if(NOT c IN_LIST expected_components)
    file(GLOB files ${prefix}/${LIBDIR}/libCranioFace${c}.* ${cmakedir}/CranioFace${c}Targets*.cmake)
    file(REMOVE ${files})
  endif()
endforeach()
downstream(install-tree ${cmakedir})
downstream(build-tree ${BUILD_DIR})

execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/UnknownComponent -B ${WORK_DIR}/unknown
  -DCranioFace_DIR=${BUILD_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "CranioFace_FOUND to FALSE" OR NOT err MATCHES "unknown component\\(s\\): NoSuchModule")
  message(FATAL_ERROR "an unknown component did not fail as expected (${rc}):\n${out}\n${err}")
endif()
string(REGEX MATCH "unknown component\\(s\\): [^\n]*" reason "${err}")
message(STATUS "unknown component: ${reason}")
