# Teledyne RDI PD6 DVL driver component (TCP or serial, through the modem folder's device link).
add_library(sbnav_dvl_component dvl_component.cpp)
target_include_directories(sbnav_dvl_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbnav_dvl_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_device_link sbnav_pd6_core nlohmann_json::nlohmann_json
                      sbnav_warnings)
