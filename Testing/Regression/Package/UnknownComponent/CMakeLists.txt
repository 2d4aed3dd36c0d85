# Must fail to configure: the package has no component NoSuchModule.
cmake_minimum_required(VERSION 3.18)
project(CranioFaceUnknownComponent LANGUAGES NONE)
find_package(CranioFace REQUIRED COMPONENTS Surface NoSuchModule)
