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

# sbnav bag as a user runs it (processes, kill -9, damaged and foreign files).
add_executable(sbnav_bag_cli_tests test_bag_cli.cpp)
target_link_libraries(sbnav_bag_cli_tests PRIVATE sbnav_mcap sbnav_runtime nlohmann_json::nlohmann_json
                      GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_bag_cli_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_bag_cli_tests sbnav)
gtest_discover_tests(sbnav_bag_cli_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "bag."
                     PROPERTIES LABELS dds)
