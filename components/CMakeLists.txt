add_subdirectory(estimator/core)
add_subdirectory(beacon_planner/core)
