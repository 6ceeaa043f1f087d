# The bridge's WebSocket server without DDS: a Boost.Beast client on loopback.
add_executable(sbnav_bridge_server_tests test_server.cpp)
target_link_libraries(sbnav_bridge_server_tests PRIVATE sbnav_bridge_component sbnav_bridge_core Boost::boost
                      Threads::Threads GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_bridge_server_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "bridge.")
