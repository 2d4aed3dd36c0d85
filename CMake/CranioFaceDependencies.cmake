# Third-party packages of the build, all from Debian 12. The CMake package does not use this file: each module
# declares what it links (cf_add_module's ITK, VTK, LIBRARIES arguments), and CranioFaceConfig.cmake finds only what
# the requested components need.

set(CRANIOFACE_ITK_COMPONENTS
  ITKCommon ITKTransform ITKTransformFactory ITKDisplacementField ITKImageGrid ITKImageFilterBase
  ITKImageIntensity ITKImageFunction ITKImageSources ITKImageStatistics ITKThresholding ITKSmoothing
  ITKMathematicalMorphology ITKBinaryMathematicalMorphology ITKConnectedComponents ITKLabelMap
  ITKDistanceMap ITKMesh ITKQuadEdgeMesh ITKOptimizers ITKRegistrationCommon ITKStatistics
  ITKIOImageBase ITKIONRRD ITKIOMeta ITKIONIFTI ITKIOGDCM ITKIOPNG ITKIOJPEG ITKIOTIFF ITKIOBMP ITKIOVTK
  ITKIOGIPL ITKIOMRC ITKIOHDF5 ITKIOMINC ITKIOBioRad ITKIOLSM ITKIOStimulate ITKIOGE ITKIOSiemens ITKIOIPL
  ITKIOTransformBase ITKIOTransformHDF5 ITKIOTransformInsightLegacy ITKIOTransformMatlab
  ITKTestKernel)
find_package(ITK 5.2 REQUIRED COMPONENTS ${CRANIOFACE_ITK_COMPONENTS})
# ITK_USE_FILE, in this build's scope only: it compiles every target here with ITK's IO factory register manager,
# which ITK's image and transform file readers and writers include, so that a translation unit including one
# registers the formats above (cfImageIO.cxx does, and libCranioFaceIO thereby registers them for its users, who
# need no ITK_USE_FILE). A module whose sources include a reader or writer links the modules of those formats:
# CRANIOFACE_ITK_IO_MODULES (ITK_FACTORY_NAMES lists <module>::<factory>::<format>).
include(${ITK_USE_FILE})
set(CRANIOFACE_ITK_IO_MODULES "")
foreach(_f IN LISTS ITK_FACTORY_NAMES)
  string(REGEX REPLACE "::.*" "" _m "${_f}")
  list(APPEND CRANIOFACE_ITK_IO_MODULES ${_m})
endforeach()
list(REMOVE_DUPLICATES CRANIOFACE_ITK_IO_MODULES)

set(CRANIOFACE_VTK_COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms CommonSystem
  FiltersCore FiltersGeneral FiltersGeometry FiltersModeling FiltersSources FiltersExtraction
  ImagingCore ImagingGeneral IOCore IOLegacy IOXML IOPLY IOGeometry)
find_package(VTK 9.1 REQUIRED COMPONENTS ${CRANIOFACE_VTK_COMPONENTS})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(TCLAP_INCLUDE_DIR tclap/CmdLine.h REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
