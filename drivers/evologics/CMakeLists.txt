add_library(sbnav_evologics_core core/src/decoder.cpp core/src/encoder.cpp core/src/ranging.cpp)
target_include_directories(sbnav_evologics_core PUBLIC core/include)
target_link_libraries(sbnav_evologics_core PUBLIC sbnav_drivers_common PRIVATE sbnav_warnings)

sbnav_add_fuzzer(NAME evologics SOURCES fuzz/fuzz_evologics.cpp LIBS sbnav_evologics_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
