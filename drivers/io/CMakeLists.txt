# The reconnecting TCP-or-serial byte link (Boost.Asio) every device driver component uses.
add_library(sbnav_drivers_io src/device_link.cpp)
target_include_directories(sbnav_drivers_io PUBLIC include)
target_link_libraries(sbnav_drivers_io PUBLIC Boost::headers Threads::Threads PRIVATE sbnav_warnings)
