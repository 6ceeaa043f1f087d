add_subdirectory(bridge/core)
add_subdirectory(estimator/component)
add_subdirectory(runtime/dds)
add_subdirectory(runtime/launch)
