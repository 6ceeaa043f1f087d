add_library(sbnav_runtime_dds src/dds.cpp src/raw.cpp src/raw_type.cpp src/topics.cpp src/component.cpp)
target_include_directories(sbnav_runtime_dds PUBLIC include)
target_link_libraries(sbnav_runtime_dds PUBLIC sbnav_msgs fastrtps fastcdr yaml-cpp Threads::Threads sbnav_yaml sbnav_log
                      PRIVATE sbnav_paths sbnav_warnings)
target_compile_definitions(sbnav_runtime_dds PRIVATE
  SBNAV_QOS_FILE_DEFAULT="${CMAKE_CURRENT_SOURCE_DIR}/qos/sbnav_qos.xml")
add_subdirectory(security)
