# The bridge's protocol core, without sockets or DDS.
add_executable(sbnav_bridge_core_tests test_protocol.cpp test_session.cpp test_client_queue.cpp test_derived.cpp)
target_link_libraries(sbnav_bridge_core_tests PRIVATE sbnav_bridge_core GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_bridge_core_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "bridge.")
