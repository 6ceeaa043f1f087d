# Launch and supervision tests: real processes (sbnav_test_child), real signals, temp folders.
add_executable(sbnav_test_child test_child.cpp)
target_link_libraries(sbnav_test_child PRIVATE sbnav_warnings)
set_target_properties(sbnav_test_child PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(sbnav_launch_tests test_launch_spec.cpp test_supervisor.cpp test_launch_cli.cpp)
target_link_libraries(sbnav_launch_tests PRIVATE sbnav_runtime_launch GTest::gtest_main Threads::Threads
                      sbnav_warnings)
target_compile_definitions(sbnav_launch_tests PRIVATE
  SBNAV_TEST_CHILD="$<TARGET_FILE:sbnav_test_child>"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_launch_tests sbnav_test_child sbnav)
gtest_discover_tests(sbnav_launch_tests TEST_PREFIX "launch." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS launch TIMEOUT 60)
