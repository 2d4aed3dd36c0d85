# Developer tools that regenerate data the repository ships (not tests, not Slicer modules): build/tools/.
cf_add_folders_below(${CMAKE_CURRENT_SOURCE_DIR})
