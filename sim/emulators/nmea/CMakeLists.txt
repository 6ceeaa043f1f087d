# The NMEA GNSS receiver emulator (Boost.Asio TCP server that gpsd reads) and its component,
# fed by the simulator's GroundTruth.
add_subdirectory(generator)

add_library(sbnav_sim_emulators_nmea_core core/src/emulator.cpp core/src/epoch.cpp)
target_include_directories(sbnav_sim_emulators_nmea_core PUBLIC core/include)
target_link_libraries(sbnav_sim_emulators_nmea_core PUBLIC sbnav_sim_emulators_nmea_generator PRIVATE Boost::boost Threads::Threads
                      sbnav_warnings)

add_library(sbnav_sim_emulators_nmea_component component/nmea_emulator_component.cpp)
target_include_directories(sbnav_sim_emulators_nmea_component PUBLIC component)
target_link_libraries(sbnav_sim_emulators_nmea_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_sim_emulators_nmea_core sbnav_geodesy sbnav_warnings)
