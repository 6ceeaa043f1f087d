# Protocol parsers of the device drivers: pure C++, no I/O, no DDS (the components that do the
# I/O build on them). Each parser of outside bytes has a libFuzzer target with a seed corpus.
add_subdirectory(common)
add_subdirectory(evologics)
add_subdirectory(beacon_packet)
add_subdirectory(pd6)
add_subdirectory(nmea)
add_subdirectory(modem_evologics)
add_subdirectory(dvl_pd6)
add_subdirectory(gnss_gpsd)
