# The bag storage: MCAP writer, reader, info and recover (no DDS), and the mock storage.
add_executable(sbnav_bag_tests
  test_mcap_roundtrip.cpp
  test_mcap_damage.cpp
  test_mcap_conformance.cpp
  test_bag_info.cpp)
target_link_libraries(sbnav_bag_tests PRIVATE sbnav_recorder_mcap GTest::gtest_main sbnav_warnings)
target_include_directories(sbnav_bag_tests PRIVATE ${PROJECT_SOURCE_DIR}/recorder/mcap/src)
target_compile_definitions(sbnav_bag_tests PRIVATE
  SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sbnav_bag_tests TEST_PREFIX "bag." DISCOVERY_TIMEOUT 60)

# Foxglove's official TypeScript reader on a bag of real CDR payloads from our writer
# (tools/mcap-check; skipped without node >= 20 / npm or the npm registry).
add_executable(sbnav_write_cdr_bag write_cdr_bag.cpp)
target_link_libraries(sbnav_write_cdr_bag PRIVATE sbnav_recorder_mcap sbnav_warnings)
foreach(compression zstd lz4 none)
  add_test(NAME bag.official_reader.cdr_bag_${compression}
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/mcap-check/ctest_check.sh
            $<TARGET_FILE:sbnav_write_cdr_bag> ${CMAKE_CURRENT_BINARY_DIR}/mcap-check ${compression})
  set_tests_properties(bag.official_reader.cdr_bag_${compression} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS node)
endforeach()

# Throughput and `bag info` timing (run by hand: sbnav_bench_mcap /tmp).
add_executable(sbnav_bench_mcap bench_mcap.cpp)
target_link_libraries(sbnav_bench_mcap PRIVATE sbnav_recorder_mcap sbnav_warnings)
