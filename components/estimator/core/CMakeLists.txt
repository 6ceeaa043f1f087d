add_library(sbnav_estimator_core
  src/dead_reckoning.cpp
  src/ekf.cpp
  src/particle_filter.cpp
  src/pf_kernels.cpp
  src/fusion.cpp
  src/bank.cpp)
target_include_directories(sbnav_estimator_core PUBLIC include)
target_link_libraries(sbnav_estimator_core PUBLIC sbnav_common Eigen3::Eigen PRIVATE sbnav_warnings)
# Vectorised sqrt/exp in the PF weight loops (inputs are validated before they get there).
set_source_files_properties(src/pf_kernels.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffast-math")
