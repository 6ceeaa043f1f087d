# Hardware in the loop: the AUV, the same components and parameter files as launch/auv.yaml,
# with the devices' addresses, the mission and the output folder set by scripts/hil-run:
# HIL_DEVICES (the world host's address as this host sees it), HIL_MISSION, HIL_OUT.
launch: hil_auv
grace_s: 5
# Every start gets its own DDS participant id, so a restarted process never takes the ports
# its dead predecessor's peers still hold for the 10 s lease (see launch/README.md).
unique_participant_ids: true
# The recorder starts at once, the others 2 s later (start_delay_s), so that it records from
# their first message.
processes:
  - name: dvl
    command: [sbnav, component, pd6, --params, launch/params/auv_dvl.yaml,
              --set, "host=${HIL_DEVICES}", --set, "port=9002", --set, "backoff_max_s=1",
              --set, "stats_file=${HIL_OUT}/stats-dvl.json"]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    output: "${HIL_OUT}/dvl.log"
  - name: modem
    command: [sbnav, component, evologics, --params, launch/params/auv_modem.yaml,
              --set, "host=${HIL_DEVICES}", --set, "port=9200", --set, "backoff_max_s=1",
              --set, "period_s=5", --set, "sound_speed_mps=1490.5",
              --set, "stats_file=${HIL_OUT}/stats-modem.json"]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    output: "${HIL_OUT}/modem.log"
  - name: estimator
    command: [sbnav, component, estimator, --params, launch/params/auv_estimator.yaml,
              --set, "estimators=${HIL_OUT}/estimators.yaml", --set, "max_range_wait_s=20",
              --set, "stats_file=${HIL_OUT}/stats-estimator.json"]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    output: "${HIL_OUT}/estimator.log"
  - name: recorder
    command: [sbnav, component, recorder, --params, launch/params/auv_recorder.yaml,
              --set, "output=${HIL_OUT}/mission.mcap", --set, "stats_file=${HIL_OUT}/stats-recorder.json",
              --set, "mission=${HIL_MISSION}"]
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    stop_stage: 1
    output: "${HIL_OUT}/recorder.log"
