# CraniofacialSurfaces: CT -> cranium, mandible and skin meshes (3D Slicer CLI module).
cf_add_cli(CraniofacialSurfaces SOURCES CraniofacialSurfaces.cxx LIBRARIES CranioFaceCLIOptions CranioFaceSurface CranioFaceIO CranioFacePipeline)
