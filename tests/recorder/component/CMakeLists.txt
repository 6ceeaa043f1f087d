# The recorder component's file naming (no DDS traffic).
add_executable(sbnav_recorder_component_tests test_recorder_paths.cpp)
target_link_libraries(sbnav_recorder_component_tests PRIVATE sbnav_recorder_component GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_recorder_component_tests TEST_PREFIX "recorder." DISCOVERY_TIMEOUT 60)
