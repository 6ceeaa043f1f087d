# The DDS front ends of the bag tools: recorder (raw-bytes readers from discovery) and player.
add_library(sbnav_recorder src/recorder.cpp src/player.cpp src/schemas.cpp)
target_include_directories(sbnav_recorder PUBLIC include)
target_link_libraries(sbnav_recorder PUBLIC sbnav_bag_storage sbnav_runtime nlohmann_json::nlohmann_json
                      PRIVATE sbnav_schemas sbnav_warnings)
