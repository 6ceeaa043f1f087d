# The recorder's DDS side (raw readers from discovery) against an in-memory storage.
add_executable(sbnav_recorder_tests test_recorder.cpp)
target_link_libraries(sbnav_recorder_tests PRIVATE sbnav_recorder_dds GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_recorder_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "recorder."
                     PROPERTIES LABELS dds)


# The player's upgrade of payloads recorded with an older schema (recorder/schema upgrade.hpp).
add_executable(sbnav_player_upgrade_tests test_player_upgrade.cpp)
target_link_libraries(sbnav_player_upgrade_tests PRIVATE sbnav_recorder_dds sbnav_recorder_schema_builtin GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_player_upgrade_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "recorder."
                     PROPERTIES LABELS dds)
