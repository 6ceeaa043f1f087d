add_executable(sbnav_runtime_tests test_dds.cpp test_component.cpp)
target_link_libraries(sbnav_runtime_tests PRIVATE sbnav_runtime GTest::gmock GTest::gtest_main
                      sbnav_warnings)
gtest_discover_tests(sbnav_runtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

# The estimator component over DDS, on a private domain and topic namespace per process.
add_executable(sbnav_estimator_component_tests test_estimator_component.cpp)
target_link_libraries(sbnav_estimator_component_tests PRIVATE sbnav_estimator_component
                      sbnav_runtime GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_estimator_component_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_estimator_component_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)

# The recorder's DDS side (raw readers from discovery) against an in-memory storage.
add_executable(sbnav_recorder_tests test_recorder.cpp)
target_link_libraries(sbnav_recorder_tests PRIVATE sbnav_recorder GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_recorder_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "recorder."
                     PROPERTIES LABELS dds)
