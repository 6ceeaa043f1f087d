# The gpsd GNSS driver: a pure TPV -> GnssFix conversion (GeographicLib) and the component
# around libgps. Debian: libgps-dev, libgeographiclib-dev.
find_library(SBNAV_LIBGPS gps REQUIRED)
find_path(SBNAV_LIBGPS_INCLUDE gps.h REQUIRED)
find_library(SBNAV_GEOGRAPHICLIB GeographicLib REQUIRED)
find_path(SBNAV_GEOGRAPHICLIB_INCLUDE GeographicLib/LocalCartesian.hpp REQUIRED)

add_library(sbnav_gnss_core src/fix_conversion.cpp)
target_include_directories(sbnav_gnss_core PUBLIC include PRIVATE ${SBNAV_GEOGRAPHICLIB_INCLUDE})
target_link_libraries(sbnav_gnss_core PRIVATE ${SBNAV_GEOGRAPHICLIB} sbnav_warnings)

add_library(sbnav_gnss_component src/gnss_component.cpp)
target_include_directories(sbnav_gnss_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${SBNAV_LIBGPS_INCLUDE})
target_link_libraries(sbnav_gnss_component PUBLIC sbnav_runtime
                      PRIVATE sbnav_gnss_core ${SBNAV_LIBGPS} nlohmann_json::nlohmann_json
                      sbnav_warnings)
