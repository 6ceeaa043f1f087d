# Teledyne RDI PD6 DVL. core/: the PD6 decoder and ensemble builder. component/: the driver
# component (`sbnav component pd6`, TCP or serial through drivers/io).
add_library(sbnav_drivers_pd6_core core/src/pd6.cpp)
target_include_directories(sbnav_drivers_pd6_core PUBLIC core/include)
target_link_libraries(sbnav_drivers_pd6_core PUBLIC sbnav_drivers_common PRIVATE sbnav_warnings)

add_library(sbnav_drivers_pd6_component component/pd6_component.cpp)
target_include_directories(sbnav_drivers_pd6_component PUBLIC component)
target_link_libraries(sbnav_drivers_pd6_component PUBLIC sbnav_runtime_dds
                      PRIVATE sbnav_drivers_io sbnav_drivers_pd6_core nlohmann_json::nlohmann_json
                      sbnav_warnings)

sbnav_add_fuzzer(NAME pd6 SOURCES fuzz/fuzz_pd6.cpp LIBS sbnav_drivers_pd6_core
                 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
