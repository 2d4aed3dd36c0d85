# CranioFaceCLIOptions: the option groups several CLIs declare (CT thresholds, the template fit's options, the
# model's options, the prediction method), each
# declared once with the defaults and limits of the library object it sets. Built with the CLIs, not installed.
add_library(CranioFaceCLIOptions STATIC src/cfCLIOptionGroups.cxx)
target_include_directories(CranioFaceCLIOptions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The CLIs' version (Slicer's module version) is the project's.
target_compile_definitions(CranioFaceCLIOptions PRIVATE CRANIOFACE_VERSION="${PROJECT_VERSION}")
target_link_libraries(CranioFaceCLIOptions PUBLIC CranioFaceCLI CranioFaceRegistration CranioFaceSurface
  CranioFacePipeline CranioFacePrediction)
