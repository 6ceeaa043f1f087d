add_library(sbnav_pd6_core core/src/pd6.cpp)
target_include_directories(sbnav_pd6_core PUBLIC core/include)
target_link_libraries(sbnav_pd6_core PUBLIC sbnav_drivers_common PRIVATE sbnav_warnings)

sbnav_add_fuzzer(NAME pd6 SOURCES fuzz/fuzz_pd6.cpp LIBS sbnav_pd6_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
