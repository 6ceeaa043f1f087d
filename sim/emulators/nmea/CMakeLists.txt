# The NMEA GNSS receiver emulator (Boost.Asio TCP server that gpsd reads) and its component,
# fed by the simulator's GroundTruth.
add_subdirectory(generator)

find_library(SBNAV_EMU_GEOGRAPHICLIB GeographicLib REQUIRED)
find_path(SBNAV_EMU_GEOGRAPHICLIB_INCLUDE GeographicLib/LocalCartesian.hpp REQUIRED)

add_library(sbnav_nmea_emulator src/emulator.cpp src/epoch.cpp)
target_include_directories(sbnav_nmea_emulator PUBLIC include)
target_link_libraries(sbnav_nmea_emulator PUBLIC sbnav_nmea PRIVATE Boost::boost Threads::Threads
                      sbnav_warnings)

add_library(sbnav_nmea_emulator_component src/nmea_emulator_component.cpp)
target_include_directories(sbnav_nmea_emulator_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${SBNAV_EMU_GEOGRAPHICLIB_INCLUDE})
target_link_libraries(sbnav_nmea_emulator_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_nmea_emulator ${SBNAV_EMU_GEOGRAPHICLIB} sbnav_warnings)
