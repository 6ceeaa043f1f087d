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

# The local frame (x north, y east, z down about a datum) on GeographicLib's LocalCartesian:
# every latitude/longitude conversion of sbnav goes through it.
find_library(SBNAV_GEOGRAPHICLIB GeographicLib REQUIRED)
find_path(SBNAV_GEOGRAPHICLIB_INCLUDE GeographicLib/LocalCartesian.hpp REQUIRED)
add_library(sbnav_geodesy src/local_frame.cpp)
target_include_directories(sbnav_geodesy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${SBNAV_GEOGRAPHICLIB_INCLUDE})
target_link_libraries(sbnav_geodesy PUBLIC Eigen3::Eigen PRIVATE ${SBNAV_GEOGRAPHICLIB} sbnav_warnings)

# sbnav's version from the git checkout (sbnav/common/version.hpp): regenerated on every build,
# rewritten only when the commit or the tree's state changed.
set(SBNAV_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
set(SBNAV_VERSION_TXT ${CMAKE_BINARY_DIR}/version.txt CACHE INTERNAL "")
add_custom_target(sbnav_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DUPSTREAM=${PROJECT_VERSION}
          -DOUT=${SBNAV_VERSION_CPP} -DOUT_TXT=${SBNAV_VERSION_TXT}
          -P ${PROJECT_SOURCE_DIR}/cmake/VersionInfo.cmake
  BYPRODUCTS ${SBNAV_VERSION_CPP} ${SBNAV_VERSION_TXT}
  COMMENT "sbnav version from git" VERBATIM)
add_library(sbnav_version ${SBNAV_VERSION_CPP})
add_dependencies(sbnav_version sbnav_version_info)
target_include_directories(sbnav_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Where the shipped files are at run time, build tree or installed package (sbnav/common/paths.hpp).
add_library(sbnav_paths src/paths.cpp)
target_include_directories(sbnav_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sbnav_paths PRIVATE sbnav_warnings)
