add_library(sbnav_common INTERFACE)
target_include_directories(sbnav_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_common INTERFACE Eigen3::Eigen)
