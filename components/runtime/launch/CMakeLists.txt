# Launch and supervision: starts, supervises and stops processes (POSIX + /proc, no DDS).
add_library(sbnav_runtime_launch
  src/spec.cpp
  src/shm_cleaner.cpp
  src/signals.cpp
  src/procfs.cpp
  src/supervisor.cpp
  src/spawn.cpp
  src/report.cpp)
target_include_directories(sbnav_runtime_launch PUBLIC include)
target_link_libraries(sbnav_runtime_launch PRIVATE sbnav_yaml yaml-cpp sbnav_warnings)
