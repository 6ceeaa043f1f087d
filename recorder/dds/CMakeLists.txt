# The DDS front ends of the bag tools: recorder (raw-bytes readers from discovery) and player.
add_library(sbnav_recorder_dds src/recorder.cpp src/player.cpp src/schemas.cpp)
target_include_directories(sbnav_recorder_dds PUBLIC include)
target_link_libraries(sbnav_recorder_dds PUBLIC sbnav_recorder_storage sbnav_runtime_dds nlohmann_json::nlohmann_json
                      PRIVATE sbnav_recorder_schema_builtin sbnav_warnings)
