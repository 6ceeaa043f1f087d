# EvoLogics S2C modem. core/: the AT protocol (decoder, encoders, ranging cycle) and the pure
# helpers of the roles (local frame, position history). component/: the driver component
# (`sbnav component evologics`), vehicle and beacon roles.
add_library(sbnav_drivers_evologics_core core/src/decoder.cpp core/src/encoder.cpp
            core/src/ranging.cpp)
target_include_directories(sbnav_drivers_evologics_core PUBLIC core/include)
target_link_libraries(sbnav_drivers_evologics_core PUBLIC sbnav_drivers_common
                      PRIVATE sbnav_warnings)

add_library(sbnav_drivers_evologics_component component/evologics_component.cpp
            component/modem_config.cpp component/modem_role.cpp component/vehicle_role.cpp
            component/beacon_role.cpp)
target_include_directories(sbnav_drivers_evologics_component PUBLIC component)
target_link_libraries(sbnav_drivers_evologics_component PUBLIC sbnav_runtime_dds sbnav_geodesy
                      PRIVATE sbnav_drivers_io sbnav_drivers_evologics_core sbnav_drivers_beacon_packet
                      nlohmann_json::nlohmann_json sbnav_warnings)

sbnav_add_fuzzer(NAME evologics SOURCES fuzz/fuzz_evologics.cpp LIBS sbnav_drivers_evologics_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
