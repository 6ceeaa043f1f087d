# Checks of the tree itself: the rules of docs/architecture.md that a grep can enforce.
add_test(NAME repo.no_fast_dds_include_outside_the_runtime
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/no_dds_outside_runtime.sh ${PROJECT_SOURCE_DIR})

# The layer map is enforced at configure time: a core that links the runtime fails it.
add_test(NAME repo.a_core_linking_the_runtime_fails_the_configuration
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_CURRENT_BINARY_DIR}/layer_selftest
          -DSBNAV_LAYER_SELFTEST=ON -DSBNAV_BUILD_TESTS=OFF
          -DSBNAV_FASTDDS_PREFIX=${SBNAV_FASTDDS_PREFIX})
set_tests_properties(repo.a_core_linking_the_runtime_fails_the_configuration PROPERTIES
  PASS_REGULAR_EXPRESSION "sbnav_estimator_core \\(cores[^\n]*links sbnav_runtime_dds \\(runtime")

# The layout convention (docs/architecture.md, Layout): include prefixes and namespaces name
# their folders.
add_test(NAME repo.include_prefixes_and_namespaces_follow_the_folders
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout_convention.sh ${PROJECT_SOURCE_DIR})

# The per-test /dev/shm guard every test runs through (tests/CMakeLists.txt): it names a test
# that leaves a Fast DDS file, and only then fails it.
add_test(NAME repo.shm_guard_names_a_test_that_leaves_a_shared_memory_file
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shm_guard_check.sh ${PROJECT_SOURCE_DIR})
