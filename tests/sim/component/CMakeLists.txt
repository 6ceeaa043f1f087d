# The simulator's journal (resume after kill -9): round trip, cut records, foreign files.
add_executable(sbnav_sim_journal_tests test_sim_journal.cpp test_sim_journal_extras.cpp)
target_link_libraries(sbnav_sim_journal_tests PRIVATE sbnav_sim_component sbnav_sim_core GTest::gtest_main
                      sbnav_warnings)
target_include_directories(sbnav_sim_journal_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/component)
gtest_discover_tests(sbnav_sim_journal_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "sim.")
