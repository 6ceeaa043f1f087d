# The Debian package (issue 21): `cmake --build build --target package` or scripts/package.sh.
#
# One binary package, `sbnav`:
#   /usr/bin/sbnav                      the CLI and every component (one executable)
#   /usr/lib/sbnav/libfastrtps.so.2.9*  the Release Fast DDS rebuild, private (see below)
#   /usr/share/sbnav/{qos,missions,launch}  QoS profiles, the missions, example launch files
#   /etc/sbnav/{launch,params}/         the vehicle launch and parameter files (conffiles)
#   /etc/default/sbnav                  the services' environment: host role, domain, bag cap
#   /lib/systemd/system/                sbnav@.service, sbnav-bag-prune.{service,timer}
#   /usr/lib/tmpfiles.d/sbnav.conf      /var/lib/sbnav/bags
#   /usr/share/doc/sbnav/               README, docs, copyright, changelog
#
# Fast DDS: a private library, not a package of its own. The Release rebuild has the same
# soname as Debian's libfastrtps2.9 (libfastrtps.so.2.9): an `sbnav-fastdds` package putting it
# in /usr/lib/x86_64-linux-gnu would have to Conflict with (or Replace) Debian's and would
# switch every other Fast DDS program on the host to our build. In /usr/lib/sbnav, found
# through sbnav's RUNPATH ($ORIGIN/../lib/sbnav, which lintian accepts for a package's private
# folder), it serves sbnav only, and Debian's libfastrtps2.9 installs beside it untouched.
# With the stock Fast DDS (SBNAV_FASTDDS_PREFIX empty) nothing is bundled and dpkg-shlibdeps
# makes the package depend on libfastrtps2.9.

include(GNUInstallDirs)

install(TARGETS sbnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(SBNAV_FASTDDS_PREFIX)
  file(GLOB sbnav_fastdds_libs "${SBNAV_FASTDDS_PREFIX}/lib/libfastrtps.so.*")
  install(FILES ${sbnav_fastdds_libs} DESTINATION ${CMAKE_INSTALL_LIBDIR}/sbnav)
  # CPACK_STRIP_FILES strips the targets only; the bundled library is a plain file.
  install(CODE "
    file(GLOB libs \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/sbnav/libfastrtps.so.*.*.*\")
    foreach(l IN LISTS libs)
      execute_process(COMMAND strip --strip-unneeded --remove-section=.comment \${l} RESULT_VARIABLE rc)
      if(NOT rc EQUAL 0)
        message(FATAL_ERROR \"strip \${l} failed\")
      endif()
    endforeach()")
endif()

# Read-only data, found at run time next to the executable (common/paths.hpp).
install(FILES components/runtime/dds/qos/sbnav_qos.xml components/runtime/dds/qos/sbnav_qos_unicast.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sbnav/qos)
install(DIRECTORY missions/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sbnav/missions)
install(DIRECTORY launch/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sbnav/launch PATTERN README.md EXCLUDE)
# Provisioning the DDS-Security keys happens on the planner's machine, but the script ships too.
install(PROGRAMS scripts/make-security DESTINATION ${CMAKE_INSTALL_DATADIR}/sbnav/scripts)

# The host's configuration: the repository's launch files, rewritten for an installed host
# (parameter files in /etc/sbnav/params, bags in /var/lib/sbnav/bags/<date>/, each process's
# output a journald stream of its own). Generated from launch/ so the two never drift.
set(sbnav_etc ${CMAKE_BINARY_DIR}/packaging/etc)
set(sbnav_conffiles "")
file(GLOB sbnav_launch_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/launch/*.yaml)
file(GLOB sbnav_param_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/launch/params/*.yaml)
foreach(f IN LISTS sbnav_launch_files sbnav_param_files)
  file(READ ${f} text)
  string(REPLACE "launch/params/" "/etc/sbnav/params/" text "${text}")
  string(REGEX REPLACE "(output|stats_file): bags/" "\\1: /var/lib/sbnav/bags/{date}/" text "${text}")
  string(REPLACE "launch/README.md" "/usr/share/doc/sbnav/launch.md" text "${text}")
  string(REPLACE "Run from the repository root:" "Installed by the sbnav package; started by" text "${text}")
  string(REGEX REPLACE "#   sbnav launch launch/([a-z]+)\\.yaml" "#   systemctl enable --now sbnav@\\1" text "${text}")
  get_filename_component(name ${f} NAME)
  if(f IN_LIST sbnav_launch_files)
    # Every process's stdout and stderr: a journald stream named by the process.
    string(REGEX REPLACE "\n(    command: [^\n]*)" "\n\\1\n    output: journal" text "${text}")
    set(dest launch)
  else()
    set(dest params)
  endif()
  file(WRITE ${sbnav_etc}/sbnav/${dest}/${name} "${text}")
  install(FILES ${sbnav_etc}/sbnav/${dest}/${name} DESTINATION /etc/sbnav/${dest})
  string(APPEND sbnav_conffiles "/etc/sbnav/${dest}/${name}\n")
endforeach()
install(FILES packaging/default/sbnav DESTINATION /etc/default)
string(APPEND sbnav_conffiles "/etc/default/sbnav\n")
file(WRITE ${CMAKE_BINARY_DIR}/packaging/control/conffiles "${sbnav_conffiles}")
foreach(s postinst prerm postrm)
  configure_file(packaging/debian/${s} ${CMAKE_BINARY_DIR}/packaging/control/${s} COPYONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                 WORLD_READ WORLD_EXECUTE)
endforeach()

install(FILES packaging/systemd/sbnav@.service packaging/systemd/sbnav-bag-prune.service
              packaging/systemd/sbnav-bag-prune.timer DESTINATION /lib/systemd/system)
install(FILES packaging/tmpfiles.d/sbnav.conf DESTINATION ${CMAKE_INSTALL_LIBDIR}/tmpfiles.d)
install(CODE "execute_process(COMMAND gzip -9n -c \"${PROJECT_SOURCE_DIR}/packaging/sbnav.1\"
                              OUTPUT_FILE \"${CMAKE_BINARY_DIR}/packaging/sbnav.1.gz\")")
install(FILES ${CMAKE_BINARY_DIR}/packaging/sbnav.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

install(FILES README.md BENCHMARKS.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES launch/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME launch.md)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
# copyright (sbnav's + the bundled Fast DDS's, Debian's own file) and changelog.Debian.gz, at
# packaging time: the version is the build's (cmake/VersionInfo.cmake).
install(CODE "
  set(SBNAV_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(SBNAV_VERSION_TXT \"${SBNAV_VERSION_TXT}\")
  set(SBNAV_FASTDDS_PREFIX \"${SBNAV_FASTDDS_PREFIX}\")
  set(SBNAV_DOC_DIR \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  include(\"${PROJECT_SOURCE_DIR}/cmake/PackageDocs.cmake\")")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sbnav)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_CONTACT "sbnav developers <sbnav@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "single-beacon acoustic navigation for AUVs (EKF and particle filter)")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "sbnav fixes an AUV's position from acoustic ranges to one moving
 beacon carried by a surface vehicle with GNSS: dead reckoning from a Doppler
 log, corrected by an extended Kalman filter and a particle filter. It ships
 the vehicle components (DVL, modem, GNSS, estimator, recorder) over Fast DDS,
 systemd units for the ASV and AUV launch files, a simulator and bag tools.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/sbnav/sbnav")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/sbnav)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gpsd, chrony")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/packaging/control/conffiles ${CMAKE_BINARY_DIR}/packaging/control/postinst
    ${CMAKE_BINARY_DIR}/packaging/control/prerm ${CMAKE_BINARY_DIR}/packaging/control/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_STRIP_FILES TRUE)
# The version is the build's, read when cpack runs (cmake/VersionInfo.cmake wrote it).
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_BINARY_DIR}/packaging/cpack-version.cmake)
file(WRITE ${CMAKE_BINARY_DIR}/packaging/cpack-version.cmake "
file(STRINGS \"${SBNAV_VERSION_TXT}\" v LIMIT_COUNT 1)
set(CPACK_PACKAGE_VERSION \"\${v}\")
set(CPACK_DEBIAN_PACKAGE_VERSION \"\${v}\")
")
include(CPack)
