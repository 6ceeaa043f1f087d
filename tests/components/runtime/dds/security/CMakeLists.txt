# DDS-Security (docs/security.md): scripts/make-security, identity selection and diagnosis, and
# over Fast DDS that only authenticated, permitted participants read or inject. The binary is
# also its own attacker peer (--peer); `ctest -R security` runs the group.
add_executable(sbnav_security_tests test_security.cpp)
target_link_libraries(sbnav_security_tests PRIVATE sbnav_runtime_dds sbnav_runtime_dds_security GTest::gtest
                      sbnav_warnings)
# Key sets shared by the binary's processes (CTest runs one per test), remade after a week.
target_compile_definitions(sbnav_security_tests PRIVATE SBNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SBNAV_SECURITY_TEST_KEYS="${CMAKE_CURRENT_BINARY_DIR}/keys")
gtest_discover_tests(sbnav_security_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "security."
                     PROPERTIES LABELS "security;dds" TIMEOUT 120)
