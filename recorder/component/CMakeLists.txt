add_library(sbnav_recorder_component recorder_component.cpp)
target_include_directories(sbnav_recorder_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbnav_recorder_component PUBLIC sbnav_runtime_dds PRIVATE sbnav_recorder_dds sbnav_recorder_mcap
                      nlohmann_json::nlohmann_json sbnav_warnings)
target_link_libraries(sbnav_recorder_component PRIVATE sbnav_version)
