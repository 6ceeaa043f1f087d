# The estimator component over DDS, on a private domain and topic namespace per process.
add_executable(sbnav_estimator_component_tests test_estimator_component.cpp test_estimator_extras.cpp)
target_link_libraries(sbnav_estimator_component_tests PRIVATE sbnav_estimator_component
                      sbnav_estimator_core sbnav_runtime_dds GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_estimator_component_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_estimator_component_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)


# Its SoundSpeedProfile topic, fed by `sbnav soundspeed publish` (the CTD stand-in).
add_executable(sbnav_estimator_sound_speed_tests test_estimator_sound_speed.cpp)
target_link_libraries(sbnav_estimator_sound_speed_tests PRIVATE sbnav_estimator_component
                      sbnav_runtime_dds GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_estimator_sound_speed_tests PRIVATE SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_estimator_sound_speed_tests sbnav)
gtest_discover_tests(sbnav_estimator_sound_speed_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds)
