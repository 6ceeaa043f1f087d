# Runtime: launch/supervision (no DDS) and the DDS runtime (the only code touching DDS).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/launch/CMakeLists.txt)
  add_subdirectory(launch)
endif()
add_subdirectory(dds)
