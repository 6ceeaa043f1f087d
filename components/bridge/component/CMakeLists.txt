add_library(sbnav_bridge_component bridge_component.cpp server.cpp live_page.cpp)
target_include_directories(sbnav_bridge_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbnav_bridge_component PUBLIC sbnav_runtime_dds sbnav_bridge_core
                      PRIVATE sbnav_recorder_schema_builtin sbnav_version Boost::boost Threads::Threads sbnav_warnings)
