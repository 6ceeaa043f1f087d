# The DDS front ends of the bag tools: recorder (raw-bytes readers from discovery) and player.
add_library(sbnav_recorder src/raw_type.cpp src/recorder.cpp src/player.cpp src/schemas.cpp)
target_include_directories(sbnav_recorder PUBLIC include)
target_link_libraries(sbnav_recorder PUBLIC sbnav_bag_storage sbnav_runtime nlohmann_json::nlohmann_json
                      PRIVATE sbnav_warnings)
target_compile_definitions(sbnav_recorder PRIVATE SBNAV_IDL_DIR="${PROJECT_SOURCE_DIR}/idl/sbnav/msg")
