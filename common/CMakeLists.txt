add_library(sbnav_common INTERFACE)
target_include_directories(sbnav_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_common INTERFACE Eigen3::Eigen)

# Declared-schema YAML reading, shared by missions and launch files.
add_library(sbnav_yaml src/yaml_schema.cpp)
target_include_directories(sbnav_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_yaml PUBLIC yaml-cpp PRIVATE sbnav_warnings)

# The process logger of components and tools (spdlog). Cores do not link it: they never log.
find_package(spdlog REQUIRED)
add_library(sbnav_log src/log.cpp)
target_include_directories(sbnav_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_log PUBLIC spdlog::spdlog PRIVATE sbnav_warnings)
