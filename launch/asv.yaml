# The ASV: GNSS through gpsd, the modem as beacon, a recorder. Run from the repository root:
#   sbnav launch launch/asv.yaml
# Device addresses and the datum are parameters in launch/params/asv_*.yaml.
launch: asv
grace_s: 5
# Every start gets its own DDS participant id, so a restarted process never takes the ports
# its dead predecessor's peers still hold for the 10 s lease (see launch/README.md).
unique_participant_ids: true
# The recorder starts at once, the others 2 s later (start_delay_s), so that it records from
# their first message.
processes:
  - name: gnss
    command: [sbnav, component, gpsd, --params, launch/params/asv_gnss.yaml]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
  - name: modem
    command: [sbnav, component, evologics, --params, launch/params/asv_modem.yaml]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
  - name: recorder
    command: [sbnav, component, recorder, --params, launch/params/asv_recorder.yaml]
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
    stop_stage: 1
  # Live view for Foxglove / Lichtblick (Foxglove WebSocket on port 8765, docs/bridge.md).
  - name: bridge
    command: [sbnav, component, bridge, --params, launch/params/asv_bridge.yaml]
    start_delay_s: 1
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
    stop_stage: 2
