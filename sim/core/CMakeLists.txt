find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(sbnav_sim_core
  src/mission_loader.cpp
  src/models.cpp
  src/simulator.cpp
  src/report.cpp
  src/sweep.cpp
  src/grid.cpp
  src/shard.cpp
  src/bound_tracker.cpp
  src/bound_report.cpp)
target_include_directories(sbnav_sim_core PUBLIC include)
target_link_libraries(sbnav_sim_core
  PUBLIC sbnav_estimator_core sbnav_beacon_planner_core sbnav_common nlohmann_json::nlohmann_json
  PRIVATE sbnav_yaml yaml-cpp Threads::Threads OpenSSL::Crypto sbnav_warnings)

# The mission loader on arbitrary bytes: a Mission that keeps every promise, or a MissionError.
sbnav_add_fuzzer(NAME mission SOURCES fuzz/fuzz_mission.cpp LIBS sbnav_sim_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
