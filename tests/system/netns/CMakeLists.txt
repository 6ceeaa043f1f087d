# Tests across network namespaces that they create (root and iproute2 needed; skipped with a
# message otherwise). `ctest -R netns`.
add_executable(sbnav_netns_tests test_hil.cpp)
target_link_libraries(sbnav_netns_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main sbnav_warnings)
target_include_directories(sbnav_netns_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(sbnav_netns_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_netns_tests sbnav)
# The HIL mission runs in real time (150 s of mission, about 170 s in all).
gtest_discover_tests(sbnav_netns_tests TEST_PREFIX "netns." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "netns;dds;gpsd;evologics;pd6" TIMEOUT 600)

# Issue 7: a link cut for 60 s (DDS over a veth, the modem driver against the emulator over a
# veth) and restored; both scenarios at once, about 100 s. The binary re-executes itself in
# the namespaces (--link-role) and starts `sbnav component`.
add_executable(sbnav_link_cut_tests test_link_cut.cpp)
target_link_libraries(sbnav_link_cut_tests PRIVATE sbnav_runtime_dds nlohmann_json::nlohmann_json
                      GTest::gtest sbnav_warnings)
target_compile_definitions(sbnav_link_cut_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_BINARY="$<TARGET_FILE:sbnav>")
add_dependencies(sbnav_link_cut_tests sbnav)
gtest_discover_tests(sbnav_link_cut_tests TEST_PREFIX "netns.link." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "netns;dds;evologics" TIMEOUT 300)
