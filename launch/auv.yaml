# The AUV: DVL (PD6), the modem in the vehicle role, the estimator (DR, EKF, PF), a recorder.
#   sbnav launch launch/auv.yaml
launch: auv
grace_s: 5
# Every start gets its own DDS participant id, so a restarted process never takes the ports
# its dead predecessor's peers still hold for the 10 s lease (see launch/README.md).
unique_participant_ids: true
# The recorder starts at once, the others 2 s later (start_delay_s), so that it records from
# their first message.
processes:
  - name: dvl
    command: [sbnav, component, pd6, --params, launch/params/auv_dvl.yaml]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
  - name: modem
    command: [sbnav, component, evologics, --params, launch/params/auv_modem.yaml]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
  - name: estimator
    command: [sbnav, component, estimator, --params, launch/params/auv_estimator.yaml]
    start_delay_s: 2
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
  - name: recorder
    command: [sbnav, component, recorder, --params, launch/params/auv_recorder.yaml]
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
    stop_stage: 1
  # Live view for Foxglove / Lichtblick (Foxglove WebSocket on port 8765, docs/bridge.md).
  # Off on the AUV: its acoustic link carries no WebSocket; enable it for bench tests on a tether.
  - name: bridge
    command: [sbnav, component, bridge, --params, launch/params/auv_bridge.yaml]
    enabled: false
    start_delay_s: 1
    restart: {max_restarts: 100, backoff_s: 1, backoff_max_s: 30}
    stop_stage: 2
