# The storage interface of sbnav bags (header only), its MCAP implementation, the DDS front
# ends (recorder, player) and the recorder component.
add_library(sbnav_recorder_storage INTERFACE)
target_include_directories(sbnav_recorder_storage INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/storage/include)
set_target_properties(sbnav_recorder_storage PROPERTIES SBNAV_FOLDER ${CMAKE_CURRENT_SOURCE_DIR}/storage)
add_subdirectory(mcap)
add_subdirectory(dds)
add_subdirectory(component)
