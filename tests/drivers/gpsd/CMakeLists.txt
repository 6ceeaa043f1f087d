# The gnss driver and the NMEA emulator. `ctest -R gpsfake`: against real gpsd (gpsfake
# replaying ../shared/data/nmea logs, the emulator read by a private gpsd), skipped when gpsd
# is absent; `ctest -R gnss\\.`: conversion, emulator and driver without gpsd.
add_library(sbnav_gnss_test_harness STATIC gpsd_harness.cpp)
target_link_libraries(sbnav_gnss_test_harness PUBLIC sbnav_runtime_dds sbnav_sim_emulators_nmea_generator PRIVATE sbnav_warnings)

add_executable(sbnav_gpsfake_tests test_gpsfake.cpp)
target_link_libraries(sbnav_gpsfake_tests PRIVATE sbnav_drivers_gpsd_component sbnav_sim_emulators_nmea_core
                      sbnav_gnss_test_harness GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_gpsfake_tests PRIVATE
  SBNAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(sbnav_gpsfake_tests TEST_PREFIX "gpsfake." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "dds;gpsd" TIMEOUT 240)

add_executable(sbnav_gnss_tests test_gnss.cpp)
target_link_libraries(sbnav_gnss_tests PRIVATE sbnav_drivers_gpsd_component sbnav_drivers_gpsd_core
                      sbnav_sim_emulators_nmea_core sbnav_gnss_test_harness GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_gnss_tests TEST_PREFIX "gnss." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)
