add_library(sbnav_common INTERFACE)
target_include_directories(sbnav_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_common INTERFACE Eigen3::Eigen)

# Declared-schema YAML reading, shared by missions and launch files.
add_library(sbnav_yaml src/yaml_schema.cpp)
target_include_directories(sbnav_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_yaml PUBLIC yaml-cpp PRIVATE sbnav_warnings)
