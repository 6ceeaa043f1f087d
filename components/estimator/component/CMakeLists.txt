add_library(sbnav_estimator_component estimator_component.cpp nav_message.cpp)
target_include_directories(sbnav_estimator_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbnav_estimator_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_estimator_core sbnav_warnings)
