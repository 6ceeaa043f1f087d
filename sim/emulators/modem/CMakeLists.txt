# Emulated EvoLogics S2C modems (TCP servers) linked by an acoustic channel.
add_library(sbnav_sim_emulators_modem_core core/src/modem_emulator.cpp)
target_include_directories(sbnav_sim_emulators_modem_core PUBLIC core/include)
target_link_libraries(sbnav_sim_emulators_modem_core PUBLIC Boost::headers Threads::Threads
                      PRIVATE sbnav_drivers_evologics_core sbnav_common sbnav_warnings)

add_library(sbnav_sim_emulators_modem_component component/modem_emulator_component.cpp)
target_include_directories(sbnav_sim_emulators_modem_component PUBLIC component)
target_link_libraries(sbnav_sim_emulators_modem_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_sim_emulators_modem_core sbnav_warnings)
