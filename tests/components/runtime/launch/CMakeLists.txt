# Launch and supervision tests: real processes (sbnav_test_child), real signals, temp folders.
add_executable(sbnav_test_child test_child.cpp)
target_link_libraries(sbnav_test_child PRIVATE sbnav_warnings)
set_target_properties(sbnav_test_child PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(sbnav_launch_tests test_launch_spec.cpp test_supervisor.cpp test_launch_cli.cpp
               test_systemd.cpp)
target_link_libraries(sbnav_launch_tests PRIVATE sbnav_runtime_launch GTest::gtest_main Threads::Threads
                      sbnav_warnings)
target_compile_definitions(sbnav_launch_tests PRIVATE
  SBNAV_TEST_CHILD="$<TARGET_FILE:sbnav_test_child>"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_launch_tests sbnav_test_child sbnav)
gtest_discover_tests(sbnav_launch_tests TEST_PREFIX "launch." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS launch TIMEOUT 60)

# `output: journal` against a real systemd-journald in a private mount namespace (root only).
add_test(NAME launch.journal.each_process_streams_to_journald_under_its_name_with_its_priorities
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/journal_check.sh $<TARGET_FILE:sbnav>)
set_tests_properties(launch.journal.each_process_streams_to_journald_under_its_name_with_its_priorities
                     PROPERTIES LABELS launch SKIP_RETURN_CODE 77 TIMEOUT 60)
