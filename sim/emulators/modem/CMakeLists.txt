# Emulated EvoLogics S2C modems (TCP servers) linked by an acoustic channel.
add_library(sbnav_modem_emulator src/modem_emulator.cpp)
target_include_directories(sbnav_modem_emulator PUBLIC include)
target_link_libraries(sbnav_modem_emulator PUBLIC Boost::headers Threads::Threads
                      PRIVATE sbnav_drivers_evologics_core sbnav_common sbnav_warnings)

add_library(sbnav_modem_emulator_component component/modem_emulator_component.cpp)
target_include_directories(sbnav_modem_emulator_component PUBLIC component)
target_link_libraries(sbnav_modem_emulator_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_modem_emulator sbnav_warnings)
