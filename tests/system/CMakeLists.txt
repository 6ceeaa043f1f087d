# Statistical acceptance: Monte Carlo over seeds, the numbers the issues ask for.
add_executable(sbnav_acceptance_tests test_consistency.cpp test_acceptance.cpp
               test_ekf_aug_acceptance.cpp test_pf_aug_acceptance.cpp)
target_link_libraries(sbnav_acceptance_tests PRIVATE sbnav_sim_core GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_acceptance_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_acceptance_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS acceptance)

# Golden outputs: sbnav sim of every mission, seeds 1-3, byte for byte against tests/data/golden.
add_executable(sbnav_golden_tests test_golden.cpp)
target_link_libraries(sbnav_golden_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_golden_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_golden_tests sbnav)
gtest_discover_tests(sbnav_golden_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "golden."
                     PROPERTIES LABELS golden TIMEOUT 900)

add_subdirectory(netns)
