# The recorder's DDS side (raw readers from discovery) against an in-memory storage.
add_executable(sbnav_recorder_tests test_recorder.cpp)
target_link_libraries(sbnav_recorder_tests PRIVATE sbnav_recorder_dds GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_recorder_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "recorder."
                     PROPERTIES LABELS dds)

