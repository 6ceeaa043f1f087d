add_executable(sbnav main.cpp cmd_sim.cpp cmd_bench.cpp)
target_compile_definitions(sbnav PRIVATE SBNAV_VERSION="${PROJECT_VERSION}")
target_link_libraries(sbnav PRIVATE sbnav_sim_core sbnav_estimator_core Boost::program_options
                      Threads::Threads sbnav_warnings)
