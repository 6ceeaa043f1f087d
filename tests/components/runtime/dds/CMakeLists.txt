add_executable(sbnav_runtime_tests test_dds.cpp test_component.cpp)
target_link_libraries(sbnav_runtime_tests PRIVATE sbnav_runtime_dds GTest::gmock GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_runtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)


# Discovery without multicast: the initial-peers profile (UDPv4 only, peers listed) between
# two processes on loopback, nothing lost.
add_test(NAME dds.discovery_with_initial_peers_unicast_profile
  COMMAND ${CMAKE_COMMAND} -E env
          SBNAV_QOS_FILE=${PROJECT_SOURCE_DIR}/components/runtime/dds/qos/sbnav_qos_unicast.xml
          $<TARGET_FILE:sbnav> bench dds --messages 2000)
set_tests_properties(dds.discovery_with_initial_peers_unicast_profile PROPERTIES LABELS dds TIMEOUT 120)


# Discovery through a Fast DDS discovery server (fast-discovery-server of Debian's
# fastdds-tools) with sbnav_qos_discovery_server.xml: on loopback, and across two network
# namespaces joined by a veth (root only). Both skip when the tool (or root) is missing.
add_executable(sbnav_discovery_server_tests test_discovery_server.cpp)
target_link_libraries(sbnav_discovery_server_tests PRIVATE sbnav_runtime_dds GTest::gtest sbnav_warnings)
target_compile_definitions(sbnav_discovery_server_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME dds.discovery_server_loopback
  COMMAND sbnav_discovery_server_tests --gtest_filter=DiscoveryServer.loopback_*)
add_test(NAME netns.discovery_server
  COMMAND sbnav_discovery_server_tests --gtest_filter=DiscoveryServer.netns_*)
set_tests_properties(dds.discovery_server_loopback netns.discovery_server PROPERTIES
  LABELS dds TIMEOUT 180 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")


add_subdirectory(security)
