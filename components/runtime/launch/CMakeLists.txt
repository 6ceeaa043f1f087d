# Launch and supervision: starts, supervises and stops processes (POSIX + /proc, no DDS).
add_library(sbnav_runtime_launch
  src/spec.cpp
  src/shm_cleaner.cpp
  src/signals.cpp
  src/procfs.cpp
  src/supervisor.cpp
  src/spawn.cpp
  src/report.cpp
  src/systemd.cpp)
target_include_directories(sbnav_runtime_launch PUBLIC include)
# libsystemd (Debian's libsystemd-dev): journald streams for `output: journal`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(sbnav_runtime_launch PRIVATE sbnav_yaml yaml-cpp PkgConfig::SYSTEMD sbnav_warnings)
