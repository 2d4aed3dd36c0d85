# Statistical skull-face models: representer (mesh <-> vector), Procrustes, PCA / PPCA with missing data,
# the model data object with statismo v0.9 HDF5 IO, face-from-skull reconstruction and evaluation.
# HDF5 (libhdf5-dev, Debian 12; already pulled in by ITK's package) stores the models.
find_package(HDF5 REQUIRED COMPONENTS C)

cf_add_module(ShapeModel
  SOURCES
    src/cfShapeRepresenter.cxx
    src/cfShapeSampleSet.cxx
    src/cfShapeModel.cxx
    src/cfPCAShapeModelEstimator.cxx
  DEPENDS Core)
target_include_directories(CranioFaceShapeModel PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(CranioFaceShapeModel PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(CranioFaceShapeModel PRIVATE ${HDF5_DEFINITIONS})

