add_subdirectory(estimator/core)
add_subdirectory(beacon_planner/core)
add_subdirectory(runtime)
add_subdirectory(estimator/component)
