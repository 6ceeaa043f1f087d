# Emulated Teledyne RDI DVL with PD6 output (TCP server).
add_library(sbnav_sim_emulators_pd6_core core/src/pd6_emulator.cpp)
target_include_directories(sbnav_sim_emulators_pd6_core PUBLIC core/include)
target_link_libraries(sbnav_sim_emulators_pd6_core PUBLIC Boost::headers Threads::Threads
                      PRIVATE sbnav_common sbnav_warnings)

add_library(sbnav_sim_emulators_pd6_component component/pd6_emulator_component.cpp)
target_include_directories(sbnav_sim_emulators_pd6_component PUBLIC component)
target_link_libraries(sbnav_sim_emulators_pd6_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_sim_emulators_pd6_core sbnav_warnings)
