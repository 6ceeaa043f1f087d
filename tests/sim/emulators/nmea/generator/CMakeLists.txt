# The NMEA sentence generator and splitter of the GNSS emulator.
add_executable(sbnav_nmea_tests test_nmea.cpp)
target_link_libraries(sbnav_nmea_tests PRIVATE sbnav_sim_emulators_nmea_generator GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_nmea_tests PRIVATE SBNAV_DRIVERS_DATA="${PROJECT_SOURCE_DIR}/tests/drivers/data"
                           SBNAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(sbnav_nmea_tests TEST_PREFIX "nmea." DISCOVERY_TIMEOUT 60)

