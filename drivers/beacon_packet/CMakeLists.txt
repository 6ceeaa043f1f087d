find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

add_library(sbnav_drivers_beacon_packet src/packet.cpp)
target_include_directories(sbnav_drivers_beacon_packet PUBLIC include)
target_link_libraries(sbnav_drivers_beacon_packet PRIVATE OpenSSL::Crypto sbnav_warnings)

sbnav_add_fuzzer(NAME beacon_packet SOURCES fuzz/fuzz_beacon_packet.cpp LIBS sbnav_drivers_beacon_packet
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
