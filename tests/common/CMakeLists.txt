# test_rng.cpp and test_local_frame.cpp are part of sbnav_core_tests (tests/CMakeLists.txt).
# The process log and the run-time paths: libraries of their own (sbnav_log, sbnav_paths).
add_executable(sbnav_common_tests test_log.cpp test_paths.cpp)
target_link_libraries(sbnav_common_tests PRIVATE sbnav_log sbnav_paths GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_common_tests TEST_PREFIX "common." DISCOVERY_TIMEOUT 60)
