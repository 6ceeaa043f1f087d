add_executable(sbnav main.cpp cmd_sim.cpp cmd_sweep.cpp cmd_sweep_plot.cpp cmd_bound.cpp cmd_bench.cpp cmd_launch.cpp cmd_component.cpp cmd_run.cpp
               cmd_bag.cpp cmd_replay.cpp cmd_bench_record.cpp cmd_bench_bridge.cpp cmd_bench_pf_aug.cpp
               cmd_render.cpp bag_scene.cpp bag_messages.cpp cmd_soundspeed.cpp cmd_soundspeed_publish.cpp replay_config.cpp
               cmd_bag_prune.cpp)
target_link_libraries(sbnav PRIVATE sbnav_sim_core sbnav_estimator_core sbnav_runtime_launch
                      sbnav_sim_component sbnav_estimator_component sbnav_recorder_component sbnav_bridge_component
                      sbnav_drivers_evologics_component sbnav_drivers_pd6_component sbnav_sim_emulators_modem_component sbnav_sim_emulators_pd6_component
                      sbnav_drivers_gpsd_component sbnav_sim_emulators_nmea_component
                      sbnav_recorder_dds sbnav_recorder_mcap sbnav_recorder_schema sbnav_render sbnav_runtime_dds yaml-cpp
                      Boost::program_options Threads::Threads sbnav_version sbnav_paths sbnav_warnings)
