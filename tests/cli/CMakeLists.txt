# The sbnav executable, as a user runs it.
add_executable(sbnav_cli_tests test_cli.cpp test_sweep_cli.cpp)
target_link_libraries(sbnav_cli_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_cli_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_cli_tests sbnav)
gtest_discover_tests(sbnav_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)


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

# sbnav bag as a user runs it (processes, kill -9, damaged and foreign files).
add_executable(sbnav_bag_cli_tests test_bag_cli.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_link_libraries(sbnav_bag_cli_tests PRIVATE sbnav_recorder_mcap sbnav_runtime_dds sbnav_runtime_launch nlohmann_json::nlohmann_json
                      opencv_core opencv_imgproc opencv_imgcodecs GTest::gtest_main sbnav_warnings)
target_include_directories(sbnav_bag_cli_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(sbnav_bag_cli_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_bag_cli_tests sbnav)
gtest_discover_tests(sbnav_bag_cli_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "bag."
                     PROPERTIES LABELS dds)

# One recorded paper mission, shared by the tests that need a real bag: sbnav run must exit 0
# (nothing lost, every published message recorded), then Foxglove's official reader decodes the
# bag, sbnav replay re-estimates it with zero divergence, and sbnav render draws it.
set(mission_bag_dir ${CMAKE_CURRENT_BINARY_DIR}/mission_bag)
add_test(NAME mission_bag.sbnav_run_records_every_message_of_the_paper_mission
  COMMAND $<TARGET_FILE:sbnav> run ${PROJECT_SOURCE_DIR}/missions/paper_sim.yaml --out ${mission_bag_dir} -q)
set_tests_properties(mission_bag.sbnav_run_records_every_message_of_the_paper_mission PROPERTIES
  FIXTURES_SETUP mission_bag RUN_SERIAL TRUE LABELS dds TIMEOUT 300)
add_test(NAME bag.official_reader.mission_bag
  COMMAND bash ${PROJECT_SOURCE_DIR}/tools/mcap-check/ctest_check.sh --bag ${mission_bag_dir}/mission.mcap
          ${CMAKE_BINARY_DIR}/tests/recorder/mcap/mcap-check)
set_tests_properties(bag.official_reader.mission_bag PROPERTIES
  FIXTURES_REQUIRED mission_bag SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS node)
add_test(NAME replay.paper_bag_replays_with_zero_divergence
  COMMAND $<TARGET_FILE:sbnav> replay ${mission_bag_dir}/mission.mcap --out ${mission_bag_dir}/replay)
set_tests_properties(replay.paper_bag_replays_with_zero_divergence PROPERTIES
  FIXTURES_REQUIRED mission_bag RUN_SERIAL TRUE LABELS dds TIMEOUT 300)

# A mission that names a file (a sound speed profile CSV) records it in the bag, and its bag
# replays with zero divergence without the mission's folder.
set(profile_bag_dir ${CMAKE_CURRENT_BINARY_DIR}/profile_bag)
add_test(NAME profile_bag.sbnav_run_records_the_sound_speed_mission
  COMMAND $<TARGET_FILE:sbnav> run ${PROJECT_SOURCE_DIR}/missions/sound_speed.yaml --out ${profile_bag_dir} -q --no-render)
set_tests_properties(profile_bag.sbnav_run_records_the_sound_speed_mission PROPERTIES
  FIXTURES_SETUP profile_bag RUN_SERIAL TRUE LABELS dds TIMEOUT 300)
add_test(NAME replay.a_bag_carries_the_files_its_mission_names
  COMMAND $<TARGET_FILE:sbnav> replay ${profile_bag_dir}/mission.mcap --out ${profile_bag_dir}/replay)
set_tests_properties(replay.a_bag_carries_the_files_its_mission_names PROPERTIES
  FIXTURES_REQUIRED profile_bag RUN_SERIAL TRUE LABELS dds TIMEOUT 300)

# sbnav replay with other estimators (--set, --estimators) on the same bag.
add_executable(sbnav_replay_cli_tests test_replay_cli.cpp)
target_link_libraries(sbnav_replay_cli_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_replay_cli_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>" MISSION_BAG_DIR="${mission_bag_dir}")
add_dependencies(sbnav_replay_cli_tests sbnav)
gtest_discover_tests(sbnav_replay_cli_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "replay."
                     PROPERTIES FIXTURES_REQUIRED mission_bag RUN_SERIAL TRUE LABELS dds TIMEOUT 300)

add_test(NAME mission_bag.every_process_log_says_what_it_did
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/repo/process_logs_say_what_they_did.sh ${mission_bag_dir})
set_tests_properties(mission_bag.every_process_log_says_what_it_did PROPERTIES
  FIXTURES_REQUIRED mission_bag LABELS dds)


# Bags with and without extra states (the old schema of tests/data/bags) through render,
# bag cat and replay.
add_executable(sbnav_extra_state_bag_tests test_extra_state_bags.cpp)
target_link_libraries(sbnav_extra_state_bag_tests PRIVATE sbnav_recorder_mcap sbnav_recorder_schema_builtin
                      sbnav_runtime_dds nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
                      GTest::gtest_main sbnav_warnings)
target_include_directories(sbnav_extra_state_bag_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(sbnav_extra_state_bag_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_extra_state_bag_tests sbnav)
gtest_discover_tests(sbnav_extra_state_bag_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "bag."
                     PROPERTIES LABELS dds)

# The replay's divergence check of extra states (header-only, cli/replay_extras.hpp).
add_executable(sbnav_replay_extras_tests test_replay_extras.cpp)
target_include_directories(sbnav_replay_extras_tests PRIVATE ${PROJECT_SOURCE_DIR}/cli)
target_link_libraries(sbnav_replay_extras_tests PRIVATE sbnav_estimator_core GTest::gtest_main sbnav_warnings)
gtest_discover_tests(sbnav_replay_extras_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "cli.")

# A bag with a cast published mid-run (sbnav run + sbnav soundspeed publish) replays exactly.
add_executable(sbnav_replay_sound_speed_tests test_replay_sound_speed.cpp)
target_link_libraries(sbnav_replay_sound_speed_tests PRIVATE GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_replay_sound_speed_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_replay_sound_speed_tests sbnav)
gtest_discover_tests(sbnav_replay_sound_speed_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS dds TIMEOUT 300)

# The posterior bound through sbnav run: summary, run folder, bag metadata.
add_executable(sbnav_run_bound_tests test_run_bound.cpp)
target_link_libraries(sbnav_run_bound_tests PRIVATE sbnav_recorder_mcap nlohmann_json::nlohmann_json
                      GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_run_bound_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_run_bound_tests sbnav)
gtest_discover_tests(sbnav_run_bound_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds RUN_SERIAL TRUE)

# The live bridge with Foxglove's official WebSocket client (tools/foxglove-check, node >= 20;
# skipped without it): a short mission watched from its start (every CDR message decoded from the
# advertised schema, counts equal the recorder's, nothing dropped, LocationFix round trip <= 1 mm),
# 10 clients of which one never reads, and bad frames against a bridge alone.
set(foxglove_check ${PROJECT_SOURCE_DIR}/tools/foxglove-check/ctest_check.sh)
set(foxglove_work ${CMAKE_CURRENT_BINARY_DIR}/foxglove-check)
add_test(NAME bridge.official_client.sees_every_recorded_message_of_a_live_run
  COMMAND bash ${foxglove_check} run $<TARGET_FILE:sbnav> ${foxglove_work}
          ${PROJECT_SOURCE_DIR}/missions/novik_bay_2014.yaml 50)
add_test(NAME bridge.official_client.ten_clients_and_a_stalled_one_do_not_slow_the_mission
  COMMAND bash ${foxglove_check} load $<TARGET_FILE:sbnav> ${foxglove_work}
          ${PROJECT_SOURCE_DIR}/missions/novik_bay_2014.yaml 50)
# The bag of the first test, played back live (sbnav bag play --live) at twice its speed.
add_test(NAME bridge.official_client.sees_every_message_of_a_bag_played_live
  COMMAND bash ${foxglove_check} play $<TARGET_FILE:sbnav> ${foxglove_work} ${foxglove_work}/run-run/mission.mcap 2)
set_tests_properties(bridge.official_client.sees_every_recorded_message_of_a_live_run PROPERTIES FIXTURES_SETUP live_bag)
set_tests_properties(bridge.official_client.sees_every_message_of_a_bag_played_live PROPERTIES FIXTURES_REQUIRED live_bag
  SKIP_RETURN_CODE 77 RUN_SERIAL TRUE LABELS "dds;node" TIMEOUT 600)
add_test(NAME bridge.official_client.bad_frames_get_a_status_or_a_close
  COMMAND bash ${foxglove_check} faults $<TARGET_FILE:sbnav> ${foxglove_work})
set_tests_properties(bridge.official_client.sees_every_recorded_message_of_a_live_run
  bridge.official_client.ten_clients_and_a_stalled_one_do_not_slow_the_mission
  bridge.official_client.bad_frames_get_a_status_or_a_close
  PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE LABELS "dds;node" TIMEOUT 600)
