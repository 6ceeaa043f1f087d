# Text fields, sentence framing and calendar arithmetic shared by the ASCII parsers.
add_library(sbnav_drivers_common src/text.cpp src/civil_time.cpp)
target_include_directories(sbnav_drivers_common PUBLIC include)
target_link_libraries(sbnav_drivers_common PRIVATE sbnav_warnings)
