# The Debian package (issue 21), CTest label `package`:
#   package.build          cpack from this build tree into package-test/ (the fixture)
#   package.debian_...     control fields, contents, conffiles, RUNPATH; the extracted sbnav's
#                          numbers against the build tree's; lintian; systemd-analyze verify
#                          and security
#   package.clean_root_... a fresh mmdebstrap'ed Debian 12 root: the offline install, sbnav sim
#                          from /usr/bin with the build tree's numbers, Debian's libfastrtps2.9
#                          untouched, upgrade, remove and purge (scripts/package-clean-root;
#                          root and network to Debian's mirror, 2-3 minutes)
# Each skips (77) where its tools are missing.
set(pkg_dir ${CMAKE_BINARY_DIR}/package-test)
add_test(NAME package.build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_package.sh ${CMAKE_BINARY_DIR} ${pkg_dir})
set_tests_properties(package.build PROPERTIES LABELS package SKIP_RETURN_CODE 77 TIMEOUT 600
                     FIXTURES_SETUP sbnav_deb)
add_test(NAME package.debian_package_has_its_files_gives_the_build_trees_numbers_and_passes_lintian_and_systemd_analyze
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_check.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${pkg_dir})
set_tests_properties(package.debian_package_has_its_files_gives_the_build_trees_numbers_and_passes_lintian_and_systemd_analyze
                     PROPERTIES LABELS package SKIP_RETURN_CODE 77 TIMEOUT 600 FIXTURES_REQUIRED sbnav_deb)
add_test(NAME package.clean_root_installs_offline_runs_the_paper_mission_and_keeps_edits_and_bags
         COMMAND sh -c "exec ${PROJECT_SOURCE_DIR}/scripts/package-clean-root ${pkg_dir}/sbnav_*.deb --root ${CMAKE_BINARY_DIR}/package-test-root")
set_tests_properties(package.clean_root_installs_offline_runs_the_paper_mission_and_keeps_edits_and_bags
                     PROPERTIES LABELS package SKIP_RETURN_CODE 77 TIMEOUT 1200 FIXTURES_REQUIRED sbnav_deb
                     ENVIRONMENT SBNAV=$<TARGET_FILE:sbnav>)
# sbnav@auv under systemd as PID 1 (systemd-nspawn), against the HIL world's emulators: the
# launcher restarts a killed component, systemd restarts a killed launcher, the bag continues
# in mission.1.mcap, the journal holds each component's log (2-3 minutes, root).
add_test(NAME package.systemd_restarts_a_killed_launcher_whose_launcher_restarts_a_killed_component
         COMMAND sh -c "exec ${CMAKE_CURRENT_SOURCE_DIR}/systemd_check.sh ${pkg_dir}/sbnav_*.deb ${CMAKE_BINARY_DIR}/package-test-systemd-root")
set_tests_properties(package.systemd_restarts_a_killed_launcher_whose_launcher_restarts_a_killed_component
                     PROPERTIES LABELS package SKIP_RETURN_CODE 77 TIMEOUT 1200 FIXTURES_REQUIRED sbnav_deb)
