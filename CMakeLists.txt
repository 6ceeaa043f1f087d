cmake_minimum_required(VERSION 3.22)
project(sbnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SBNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SBNAV_WERROR "Treat warnings as errors" OFF)

include(cmake/Warnings.cmake)
include(cmake/Fuzz.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)

# Fast DDS 2.9: by default the Release rebuild of Debian's source package that
# scripts/build-fastdds-release.sh caches (see docs/fastdds-build.md); with
# SBNAV_FASTDDS_PREFIX empty, Debian's stock libfastrtps-dev.
set(SBNAV_FASTDDS_PREFIX "" CACHE PATH "Prefix of the Release Fast DDS build (empty: system)")
if(NOT "${SBNAV_FASTDDS_PREFIX}" STREQUAL "${SBNAV_FASTDDS_PREFIX_USED}")
  unset(fastrtps_DIR CACHE)  # switching between the Release build and the stock package
  unset(fastcdr_DIR CACHE)
  set(SBNAV_FASTDDS_PREFIX_USED "${SBNAV_FASTDDS_PREFIX}" CACHE INTERNAL "")
endif()
if(SBNAV_FASTDDS_PREFIX)
  list(PREPEND CMAKE_PREFIX_PATH ${SBNAV_FASTDDS_PREFIX})
  # Same soname as Debian's library: an installed sbnav finds its own copy, which the
  # package ships privately in <prefix>/lib/sbnav (cmake/Package.cmake says why).
  set(CMAKE_INSTALL_RPATH "\$ORIGIN/../lib/sbnav")
endif()
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
message(STATUS "sbnav: Fast DDS from ${fastrtps_DIR}")

# Before any add_subdirectory: fuzz targets anywhere register their corpus replay as a test.
if(SBNAV_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(idl)
add_subdirectory(recorder/schema)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(components)
add_subdirectory(drivers)
add_subdirectory(recorder)
add_subdirectory(render)
add_subdirectory(cli)

if(SBNAV_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# The fuzz targets and their corpora, one "name=corpus" per line, for scripts/fuzz.sh.
get_property(sbnav_fuzzers GLOBAL PROPERTY SBNAV_FUZZERS)
string(REPLACE ";" "\n" sbnav_fuzzers "${sbnav_fuzzers}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzzers.txt "${sbnav_fuzzers}\n")

# The layer map of docs/architecture.md: a target linking a layer it may not depend on fails here.
include(cmake/Layers.cmake)
if(SBNAV_LAYER_SELFTEST)  # tests/repo: a core linking the runtime must fail the configuration
  target_link_libraries(sbnav_estimator_core PRIVATE sbnav_runtime_dds)
endif()
sbnav_check_layers()

# Install rules and the Debian package (cmake --build build --target package).
include(cmake/Package.cmake)
