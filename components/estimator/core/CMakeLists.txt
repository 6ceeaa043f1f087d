add_library(sbnav_estimator_core
  src/dead_reckoning.cpp
  src/ekf.cpp
  src/particle_filter.cpp
  src/pf_kernels.cpp
  src/fusion.cpp
  src/bank.cpp
  src/estimator_set.cpp
  src/registry.cpp
  src/aug_model.cpp
  src/ekf_aug.cpp
  src/pf_aug.cpp
  src/sound_speed.cpp
  src/sound_speed_correction.cpp
  src/bound.cpp
  # One file per estimator type (listed in src/registry.cpp).
  src/estimators/dr.cpp
  src/estimators/ekf_estimator.cpp
  src/estimators/pf_estimator.cpp
  src/estimators/ekf_aug.cpp
  src/estimators/pf_aug_estimator.cpp)
target_include_directories(sbnav_estimator_core PUBLIC include)
# sbnav_yaml: each estimator type reads its own settings (registry.hpp).
target_link_libraries(sbnav_estimator_core PUBLIC sbnav_common sbnav_yaml Eigen3::Eigen PRIVATE sbnav_warnings)
# The PF kernels (src/pf_kernels.cpp) are SSE2 intrinsics at the x86-64 baseline and take no
# -ffast-math, -march or libmvec: the same seed gives the same bits on every x86-64 CPU.
