# Tests of the device-driver protocol parsers, on byte fixtures (tests/drivers/data), the
# shared real recordings (../shared/data, skipped with a message when absent) and bad input.
# Groups run with `ctest -R evologics`, `-R pd6`, `-R beacon_packet`, `-R nmea`.
set(SBNAV_DRIVERS_TEST_DEFS
  SBNAV_DRIVERS_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SBNAV_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(sbnav_evologics_tests evologics/test_evologics_decoder.cpp evologics/test_evologics_encoder.cpp
               evologics/test_evologics_ranging.cpp)
target_link_libraries(sbnav_evologics_tests PRIVATE sbnav_drivers_evologics_core sbnav_drivers_beacon_packet
                      GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_evologics_tests PRIVATE ${SBNAV_DRIVERS_TEST_DEFS})
gtest_discover_tests(sbnav_evologics_tests TEST_PREFIX "evologics." DISCOVERY_TIMEOUT 60)

add_executable(sbnav_beacon_packet_tests beacon_packet/test_beacon_packet.cpp)
target_link_libraries(sbnav_beacon_packet_tests PRIVATE sbnav_drivers_beacon_packet GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_beacon_packet_tests TEST_PREFIX "beacon_packet." DISCOVERY_TIMEOUT 60)

add_executable(sbnav_pd6_tests pd6/test_pd6.cpp)
target_link_libraries(sbnav_pd6_tests PRIVATE sbnav_drivers_pd6_core GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_pd6_tests PRIVATE ${SBNAV_DRIVERS_TEST_DEFS})
gtest_discover_tests(sbnav_pd6_tests TEST_PREFIX "pd6." DISCOVERY_TIMEOUT 60)

# The helpers the ASCII parsers share (fields, framing, calendar).
add_executable(sbnav_drivers_common_tests common/test_framer.cpp)
target_link_libraries(sbnav_drivers_common_tests PRIVATE sbnav_drivers_common GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_drivers_common_tests TEST_PREFIX "drivers." DISCOVERY_TIMEOUT 60)
add_subdirectory(io)
add_subdirectory(gpsd)
