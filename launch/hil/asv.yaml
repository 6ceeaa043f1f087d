# Hardware in the loop: the ASV, the same components and parameter files as launch/asv.yaml,
# with the devices' addresses and the output folder set by scripts/hil-run: HIL_DEVICES (the
# world host's address as this host sees it) and HIL_OUT.
launch: hil_asv
grace_s: 5
# Every start gets its own DDS participant id, so a restarted process never takes the ports
# its dead predecessor's peers still hold for the 10 s lease (see launch/README.md).
unique_participant_ids: true
# The recorder starts at once, the others 2 s later (start_delay_s), so that it records from
# their first message.
processes:
  - name: gnss
    command: [sbnav, component, gpsd, --params, launch/params/asv_gnss.yaml,
              --set, "host=${HIL_DEVICES}", --set, "reconnect_max_s=1",
              --set, "stats_file=${HIL_OUT}/stats-gnss.json"]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    output: "${HIL_OUT}/gnss.log"
  - name: modem
    command: [sbnav, component, evologics, --params, launch/params/asv_modem.yaml,
              --set, "host=${HIL_DEVICES}", --set, "port=9201", --set, "backoff_max_s=1",
              --set, "period_s=5", --set, "stats_file=${HIL_OUT}/stats-modem.json"]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    output: "${HIL_OUT}/modem.log"
  - name: recorder
    command: [sbnav, component, recorder, --params, launch/params/asv_recorder.yaml,
              --set, "output=${HIL_OUT}/mission.mcap", --set, "stats_file=${HIL_OUT}/stats-recorder.json"]
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 5}
    stop_stage: 1
    output: "${HIL_OUT}/recorder.log"
