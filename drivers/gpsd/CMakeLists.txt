# GNSS through gpsd. core/: the pure TPV -> GnssFix conversion (the local frame of common/). component/:
# the gpsd client component around libgps (`sbnav component gpsd`).
# Debian: libgps-dev, libgeographiclib-dev.
find_library(SBNAV_LIBGPS gps REQUIRED)
find_path(SBNAV_LIBGPS_INCLUDE gps.h REQUIRED)

add_library(sbnav_drivers_gpsd_core core/src/fix_conversion.cpp)
target_include_directories(sbnav_drivers_gpsd_core PUBLIC core/include)
target_link_libraries(sbnav_drivers_gpsd_core PRIVATE sbnav_geodesy sbnav_warnings)

add_library(sbnav_drivers_gpsd_component component/gpsd_component.cpp)
target_include_directories(sbnav_drivers_gpsd_component PUBLIC component
                           PRIVATE ${SBNAV_LIBGPS_INCLUDE})
target_link_libraries(sbnav_drivers_gpsd_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_drivers_gpsd_core ${SBNAV_LIBGPS} nlohmann_json::nlohmann_json
                      sbnav_warnings)
