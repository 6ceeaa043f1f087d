# EvoLogics S2C modem driver component (Boost.Asio TCP or serial), and the reconnecting device
# link the device drivers share (io/: also used by drivers/dvl_pd6).
add_library(sbnav_device_link io/src/device_link.cpp)
target_include_directories(sbnav_device_link PUBLIC io/include)
target_link_libraries(sbnav_device_link PUBLIC Boost::headers Threads::Threads PRIVATE sbnav_warnings)

add_library(sbnav_modem_helpers INTERFACE)
target_include_directories(sbnav_modem_helpers INTERFACE include)

add_library(sbnav_modem_component component/modem_component.cpp component/modem_config.cpp
            component/modem_role.cpp component/vehicle_role.cpp component/beacon_role.cpp)
target_include_directories(sbnav_modem_component PUBLIC component)
target_link_libraries(sbnav_modem_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_device_link sbnav_modem_helpers sbnav_evologics_core
                      sbnav_beacon_packet nlohmann_json::nlohmann_json sbnav_warnings)
