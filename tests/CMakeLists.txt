find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the pure cores (no DDS, no files beyond the missions folder).
add_executable(sbnav_core_tests
  test_rng.cpp
  test_dead_reckoning.cpp
  test_ekf.cpp
  test_particle_filter.cpp
  test_bank.cpp
  test_planner.cpp
  test_mission_loader.cpp
  test_sim_models.cpp
  test_simulator.cpp
  test_sim_realism.cpp
  test_fusion.cpp
  test_estimators.cpp
  test_bound.cpp)
target_link_libraries(sbnav_core_tests PRIVATE sbnav_sim_core GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_core_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_core_tests DISCOVERY_TIMEOUT 60)

# Statistical acceptance: Monte Carlo over seeds, the numbers the issues ask for.
add_executable(sbnav_acceptance_tests test_consistency.cpp test_acceptance.cpp)
target_link_libraries(sbnav_acceptance_tests PRIVATE sbnav_sim_core GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_acceptance_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_acceptance_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS acceptance)

# The sbnav executable, as a user runs it.
add_executable(sbnav_cli_tests test_cli.cpp)
target_link_libraries(sbnav_cli_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_cli_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_cli_tests sbnav)
gtest_discover_tests(sbnav_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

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

# A vehicle's estimator reads its own estimators file (issue 16): the estimator component must
# not link the simulator. Its link closure as CMake sees it at configure time, then checked.
function(sbnav_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" t "${t}")
    if(NOT TARGET "${t}" OR "${t}" IN_LIST seen)
      continue()
    endif()
    list(APPEND seen "${t}")
    get_target_property(libs "${t}" LINK_LIBRARIES)
    get_target_property(ilibs "${t}" INTERFACE_LINK_LIBRARIES)
    foreach(l IN LISTS libs ilibs)
      if(l AND NOT l MATCHES "-NOTFOUND$")
        list(APPEND todo "${l}")
      endif()
    endforeach()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()
sbnav_link_closure(sbnav_estimator_component estimator_component_links)
string(REPLACE ";" "\n" estimator_component_links "${estimator_component_links}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/estimator_component_links.txt "${estimator_component_links}\n")
add_test(NAME repo.estimator_component_does_not_link_the_simulator
  COMMAND bash -c "f=${CMAKE_CURRENT_BINARY_DIR}/estimator_component_links.txt; grep -qx sbnav_estimator_core $f || { echo 'no link closure in '$f; exit 1; }; if grep -qx 'sbnav_sim_core' $f; then echo 'sbnav_estimator_component links sbnav_sim_core:'; cat $f; exit 1; fi")

# The README promises one test command and .ci/run must run exactly it.
add_test(NAME repo.readme_test_command_is_what_ci_runs
  COMMAND bash -c "sed 's/^ *//' README.md | grep -qxF \"$(tail -n 1 .ci/run)\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_subdirectory(repo)
# No source file outside tests/ over 600 lines: a longer one holds several things (issue 15).
add_test(NAME repo.no_source_file_outside_tests_over_600_lines
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DMAX_LINES=600
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckSourceLength.cmake)
add_test(NAME repo.source_length_check_names_the_files_over_its_limit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DMAX_LINES=1
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckSourceLength.cmake)
set_tests_properties(repo.source_length_check_names_the_files_over_its_limit PROPERTIES
  PASS_REGULAR_EXPRESSION "longer than 1 lines.*  [0-9]+ cli/main.cpp")
add_subdirectory(runtime)
add_subdirectory(launch)
add_subdirectory(security)
add_subdirectory(schema)

# sbnav run end to end over Fast DDS (several processes; RUN_SERIAL so that its /dev/shm check
# sees no other test's participants).
add_executable(sbnav_run_tests test_run.cpp)
target_link_libraries(sbnav_run_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_run_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_run_tests sbnav)
gtest_discover_tests(sbnav_run_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds RUN_SERIAL TRUE)
# The posterior bound through sbnav run: summary, run folder, bag metadata.
add_executable(sbnav_run_bound_tests test_run_bound.cpp)
target_link_libraries(sbnav_run_bound_tests PRIVATE sbnav_recorder_mcap nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_run_bound_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_run_bound_tests sbnav)
gtest_discover_tests(sbnav_run_bound_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds RUN_SERIAL TRUE)
add_subdirectory(render)
add_subdirectory(drivers)
add_subdirectory(recorder)
add_subdirectory(netns)
