# The IDL parser, the dynamic CDR codec and the embedded schemas (recorder/schema).
add_executable(sbnav_schema_tests test_idl_parser.cpp test_cdr.cpp test_builtin_roundtrip.cpp
               test_foreign_schemas.cpp test_idl_embed.cpp test_upgrade.cpp)
target_link_libraries(sbnav_schema_tests PRIVATE sbnav_recorder_schema_builtin sbnav_msgs GTest::gtest_main
                      sbnav_warnings)
target_compile_definitions(sbnav_schema_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_IDL_EMBED="$<TARGET_FILE:sbnav_idl_embed>")
gtest_discover_tests(sbnav_schema_tests TEST_PREFIX "schema." DISCOVERY_TIMEOUT 60)
