# Device drivers, one folder per device: core/ the protocol parser (pure C++, no I/O, no DDS;
# each parser of outside bytes has a libFuzzer target with a seed corpus), component/ the
# component that does the I/O and publishes. io/ is the reconnecting link they share.
add_subdirectory(common)
add_subdirectory(io)
add_subdirectory(beacon_packet)
add_subdirectory(evologics)
add_subdirectory(pd6)
add_subdirectory(gpsd)
