cmake_minimum_required(VERSION 3.18)
# C is enabled as well as C++: ITK's HDF5 module runs a C try_compile while configuring.
project(CranioFace VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(BUILD_SHARED_LIBS "Build the CranioFace module libraries as shared libraries" ON)
option(CRANIOFACE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CRANIOFACE_BUILD_EXAMPLES "Build the example programs" ON)

# build/bin holds the 3D Slicer modules only (cf_add_cli puts them there): Slicer runs every program of a module
# path with --xml. Any other program lands in build/tools unless its folder says otherwise.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# Real data used by some tests; those tests skip with a message when the folder is absent.
set(_cf_default_shared "${PROJECT_SOURCE_DIR}/../shared/data")
if(NOT EXISTS "${_cf_default_shared}/headsq/headsq.nhdr")
  set(_cf_default_shared "")
endif()
set(CRANIOFACE_DATA_DIR "${_cf_default_shared}" CACHE PATH
  "Folder holding optional real data (headsq/headsq.nhdr); empty to skip real-data tests")

include(CMake/CranioFaceDependencies.cmake)
include(CMake/CranioFaceModule.cmake)
include(CMake/CranioFaceSanitizers.cmake)

# BUILD_TESTING (default ON) and enable_testing(), without CDash's dashboard targets (Nightly, Experimental, ...).
set_property(GLOBAL PROPERTY CTEST_TARGETS_ADDED 1)
include(CTest)
if(BUILD_TESTING)
  include(GoogleTest)
  find_package(GTest REQUIRED)
endif()

# Modules in dependency order; each defines the library CranioFace<Name>.
# CRANIOFACE_MODULES may be narrowed on the command line (-DCRANIOFACE_MODULES="Core;IO") to build a part.
set(_cf_all_modules "Core;IO;Registration;Surface;Phantom;ShapeModel;Prediction;Pipeline")
set(CRANIOFACE_MODULES "${_cf_all_modules}" CACHE STRING "Modules to build, in dependency order")
# A build tree configured with an older full list (before the Pipeline module, before Surface used Registration, or
# before face prediction left ShapeModel for the Prediction module) keeps it: bring it up to date.
if(CRANIOFACE_MODULES STREQUAL "Core;IO;Surface;Phantom;Registration;ShapeModel"
   OR CRANIOFACE_MODULES STREQUAL "Core;IO;Surface;Phantom;Registration;ShapeModel;Pipeline"
   OR CRANIOFACE_MODULES STREQUAL "Core;IO;Registration;Surface;Phantom;ShapeModel;Pipeline")
  set(CRANIOFACE_MODULES "${_cf_all_modules}" CACHE STRING "Modules to build, in dependency order" FORCE)
endif()
foreach(_m IN LISTS CRANIOFACE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/Modules/${_m}/CMakeLists.txt)
    add_subdirectory(Modules/${_m})
  endif()
endforeach()
# The programs, tests and test-support libraries below are not part of the package: they link ITK and VTK as a
# whole (every component this build found), as ITK_USE_FILE's register manager, compiled into them, expects.
link_libraries(${ITK_LIBRARIES} ${VTK_LIBRARIES})

# The test-support libraries (Modules/TestSupport: shared fixtures and synthetic meshes), after the modules since one
# of them needs Pipeline; the module tests link them by name. Not a module of the package: never installed.
if(BUILD_TESTING OR CRANIOFACE_BUILD_BENCHMARKS)
  add_subdirectory(Modules/TestSupport)
endif()

add_subdirectory(Applications)
if(CRANIOFACE_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/Examples/CMakeLists.txt)
  add_subdirectory(Examples)
endif()
if(BUILD_TESTING OR CRANIOFACE_BUILD_BENCHMARKS)
  add_subdirectory(Testing)
endif()

include(CMake/CranioFacePackage.cmake)
