# TemplateMeshRegistration: template mesh -> fitted mesh, transform and displacement field (3D Slicer CLI module).
# Its regression tests (real fits, Slicer-style run, bad input) are in Testing/Regression/Registration.
cf_add_cli(TemplateMeshRegistration SOURCES TemplateMeshRegistration.cxx
  LIBRARIES CranioFaceCLIOptions CranioFaceRegistration CranioFaceIO)
