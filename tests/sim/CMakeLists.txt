add_subdirectory(component)
add_subdirectory(emulators/nmea/generator)
