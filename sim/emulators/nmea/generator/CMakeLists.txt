# The NMEA 0183 generator (GGA, RMC, GST, GSA) the emulator writes and the splitter the tests
# check its lines with; also used by the gpsd driver's tests to feed gpsfake.
add_library(sbnav_sim_emulators_nmea_generator src/nmea.cpp)
target_include_directories(sbnav_sim_emulators_nmea_generator PUBLIC include)
target_link_libraries(sbnav_sim_emulators_nmea_generator PUBLIC sbnav_drivers_common PRIVATE sbnav_warnings)

sbnav_add_fuzzer(NAME nmea SOURCES fuzz/fuzz_nmea.cpp LIBS sbnav_sim_emulators_nmea_generator
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
