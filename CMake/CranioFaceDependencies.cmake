# Third-party packages, all from Debian 12. The same list is used by CranioFaceConfig.cmake for
# downstream projects, so keep the two in step (CranioFaceConfig.cmake.in includes this file).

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
include(${ITK_USE_FILE})

set(CRANIOFACE_VTK_COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms CommonSystem
  FiltersCore FiltersGeneral FiltersGeometry FiltersModeling FiltersSources FiltersExtraction
  ImagingCore ImagingGeneral IOCore IOLegacy IOXML IOPLY IOGeometry)
find_package(VTK 9.1 REQUIRED COMPONENTS ${CRANIOFACE_VTK_COMPONENTS})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(TCLAP_INCLUDE_DIR tclap/CmdLine.h REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
