# Driver components against their device emulators over loopback TCP, DDS on a private domain
# per process. `ctest -R evologics` / `-R pd6` include them.
add_executable(sbnav_modem_io_tests test_modem_io.cpp)
target_link_libraries(sbnav_modem_io_tests PRIVATE sbnav_drivers_evologics_component sbnav_sim_emulators_modem_component
                      sbnav_sim_emulators_modem_core sbnav_drivers_evologics_core sbnav_drivers_beacon_packet sbnav_runtime_dds
                      Boost::headers GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_modem_io_tests TEST_PREFIX "evologics.io." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)

add_executable(sbnav_pd6_io_tests test_pd6_io.cpp)
target_link_libraries(sbnav_pd6_io_tests PRIVATE sbnav_drivers_pd6_component sbnav_sim_emulators_pd6_component
                      sbnav_sim_emulators_pd6_core sbnav_drivers_pd6_core sbnav_runtime_dds GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_pd6_io_tests TEST_PREFIX "pd6.io." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)

add_executable(sbnav_modem_relay_io_tests test_modem_relay_io.cpp)
target_link_libraries(sbnav_modem_relay_io_tests PRIVATE sbnav_drivers_evologics_component sbnav_sim_emulators_modem_core
                      sbnav_drivers_evologics_core sbnav_drivers_beacon_packet sbnav_runtime_dds
                      Boost::headers GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_modem_relay_io_tests TEST_PREFIX "evologics.relay." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)

# The serial path: DeviceLink, the DVL and the modem drivers on pseudo-terminals, the test
# playing the device on the master side. `ctest -R serial`.
add_executable(sbnav_serial_io_tests test_serial_io.cpp)
target_link_libraries(sbnav_serial_io_tests PRIVATE sbnav_drivers_pd6_component sbnav_drivers_evologics_component
                      sbnav_drivers_io sbnav_drivers_evologics_core
                      sbnav_drivers_beacon_packet sbnav_runtime_dds Boost::headers GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_serial_io_tests TEST_PREFIX "drivers.serial." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)
