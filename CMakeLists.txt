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

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(components)
add_subdirectory(sim)
add_subdirectory(cli)

if(SBNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
