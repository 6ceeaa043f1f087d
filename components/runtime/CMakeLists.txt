# Runtime: launch/supervision (no DDS), and the DDS runtime (added with the Fast DDS build).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/launch/CMakeLists.txt)
  add_subdirectory(launch)
endif()
