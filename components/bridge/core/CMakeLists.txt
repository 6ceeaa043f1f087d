add_library(sbnav_bridge_core src/protocol.cpp src/session.cpp src/client_queue.cpp src/derived.cpp)
target_include_directories(sbnav_bridge_core PUBLIC include)
target_link_libraries(sbnav_bridge_core PUBLIC nlohmann_json::nlohmann_json sbnav_geodesy PRIVATE sbnav_warnings)

# What a client sends: JSON control messages and binary frames, through the parser and a session.
sbnav_add_fuzzer(NAME bridge_protocol SOURCES fuzz/fuzz_bridge_protocol.cpp LIBS sbnav_bridge_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/bridge_protocol)
