# Emulated Teledyne RDI DVL with PD6 output (TCP server).
add_library(sbnav_pd6_emulator src/pd6_emulator.cpp)
target_include_directories(sbnav_pd6_emulator PUBLIC include)
target_link_libraries(sbnav_pd6_emulator PUBLIC Boost::headers Threads::Threads
                      PRIVATE sbnav_common sbnav_warnings)

add_library(sbnav_pd6_emulator_component component/pd6_emulator_component.cpp)
target_include_directories(sbnav_pd6_emulator_component PUBLIC component)
target_link_libraries(sbnav_pd6_emulator_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_pd6_emulator sbnav_warnings)
