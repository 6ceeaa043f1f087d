# The estimator component over DDS, on a private domain and topic namespace per process.
add_executable(sbnav_estimator_component_tests test_estimator_component.cpp test_estimator_extras.cpp)
target_link_libraries(sbnav_estimator_component_tests PRIVATE sbnav_estimator_component
                      sbnav_estimator_core sbnav_runtime_dds GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_estimator_component_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_estimator_component_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)

