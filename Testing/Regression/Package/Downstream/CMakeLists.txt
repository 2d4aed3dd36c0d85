# A project outside CranioFace using two of its components; RunDownstream.cmake configures it against the install
# tree and the build tree.
cmake_minimum_required(VERSION 3.18)
project(CranioFaceDownstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(CranioFace REQUIRED COMPONENTS Surface ShapeModel)
# What the package loaded and asked of ITK and VTK, for RunDownstream.cmake to check.
message(STATUS "CranioFace components: ${CranioFace_LOADED_COMPONENTS}")
message(STATUS "CranioFace ITK modules: ${CranioFace_ITK_MODULES}")
message(STATUS "CranioFace VTK modules: ${CranioFace_VTK_MODULES}")
add_executable(downstream main.cxx)
target_link_libraries(downstream PRIVATE CranioFace::Surface CranioFace::ShapeModel)
