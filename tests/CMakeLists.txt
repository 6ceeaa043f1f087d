find_package(GTest REQUIRED)
include(GoogleTest)

# Every test executable runs through tests/support/shm_guard.sh (CTest and gtest_discover_tests
# prefix a target's CROSSCOMPILING_EMULATOR, which new targets take from this variable): a test
# that leaves a Fast DDS file in /dev/shm fails and is named. SBNAV_SHM_GUARD=0 turns it off.
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_SOURCE_DIR}/support/shm_guard.sh)

# Tests mirror the source tree: tests/<folder>/ tests <folder>/ (tests/components/estimator/core
# the estimator core, tests/drivers/pd6 the PD6 driver, ...). tests/cli runs the sbnav executable,
# tests/system the whole system (statistical acceptance, golden outputs, network namespaces),
# tests/repo checks the tree, tests/support holds what several tests share. Every test includes
# shared helpers from here: "support/process.hpp".
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

# Unit tests of the pure cores (no DDS, no files beyond the missions folder).
# One binary for the cores of every folder; each file sits in the folder of what it tests.
add_executable(sbnav_core_tests
  common/test_rng.cpp
  common/test_local_frame.cpp
  components/estimator/core/test_dead_reckoning.cpp
  components/estimator/core/test_ekf.cpp
  components/estimator/core/test_particle_filter.cpp
  components/estimator/core/test_bank.cpp
  components/estimator/core/test_fusion.cpp
  components/estimator/core/test_estimators.cpp
  components/estimator/core/test_ekf_aug.cpp
  components/estimator/core/test_pf_aug.cpp
  components/estimator/core/test_extra_states.cpp
  components/estimator/core/test_sound_speed_correction.cpp
  components/estimator/core/test_bound.cpp
  components/beacon_planner/core/test_planner.cpp
  sim/core/test_mission_loader.cpp
  sim/core/test_sim_models.cpp
  sim/core/test_simulator.cpp
  sim/core/test_sim_realism.cpp
  sim/core/test_study.cpp)
target_link_libraries(sbnav_core_tests PRIVATE sbnav_sim_core sbnav_geodesy GTest::gtest_main sbnav_warnings)
target_compile_definitions(sbnav_core_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_core_tests DISCOVERY_TIMEOUT 60)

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

add_subdirectory(common)
add_subdirectory(components)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(scripts)
add_subdirectory(system)
add_subdirectory(render)
add_subdirectory(drivers)
add_subdirectory(recorder)


# Time per cycle of ekf_aug: ./build/bin/sbnav_ekf_aug_bench (Google Benchmark, BENCHMARKS.md).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(sbnav_ekf_aug_bench components/estimator/core/bench_ekf_aug.cpp)
  target_link_libraries(sbnav_ekf_aug_bench PRIVATE sbnav_estimator_core benchmark::benchmark
                        sbnav_warnings)
endif()
add_subdirectory(packaging)
