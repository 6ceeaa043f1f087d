# Hardware in the loop: the "world" host. The simulator moves the vehicles (ground truth only,
# on the UTC clock) and the device emulators turn the truth into what the vehicles' devices
# would say: the EvoLogics modems (one TCP port each), the AUV's PD6 DVL, the ASV's GNSS
# receiver (NMEA) behind a real gpsd. Started by scripts/hil-run in the world network
# namespace, with HIL_MISSION (mission file) and HIL_OUT (this host's output folder) set.
launch: hil_world
grace_s: 5
processes:
  - name: sim
    command: [sbnav, component, sim, --params, launch/hil/params/world_sim.yaml,
              --set, "mission=${HIL_MISSION}", --set, "out=${HIL_OUT}",
              --set, "epoch_file=${HIL_OUT}/epoch_ns"]
    role: main
    restart: {max_restarts: 0}
    output: "${HIL_OUT}/sim.log"
  - name: modems
    command: [sbnav, component, modem_emulator, --params, launch/hil/params/world_modems.yaml]
    restart: {max_restarts: 0}
    output: "${HIL_OUT}/modems.log"
  - name: dvl
    command: [sbnav, component, pd6_emulator, --params, launch/hil/params/world_dvl.yaml]
    restart: {max_restarts: 0}
    output: "${HIL_OUT}/dvl.log"
  - name: gnss
    command: [sbnav, component, nmea_emulator, --params, launch/hil/params/world_gnss.yaml,
              --set, "port_file=${HIL_OUT}/nmea.port"]
    restart: {max_restarts: 0}
    output: "${HIL_OUT}/gnss.log"
  # The ASV reads its GNSS through a real gpsd, as on the boat (-G: listen on every address;
  # unshare --ipc: its SysV shared-memory export dies with it). gpsd gives up on a device it
  # cannot open at start and stays up without it, so it starts once the NMEA emulator
  # listens (its port file exists).
  - name: gpsd
    command: [sh, -c, 'until [ -s "$0" ]; do sleep 0.1; done; exec unshare --ipc gpsd -N -n -G -b -S 2947 -F "$1" tcp://127.0.0.1:10110',
              "${HIL_OUT}/nmea.port", "${HIL_OUT}/gpsd.sock"]
    restart: {max_restarts: 3, backoff_s: 0.5, backoff_max_s: 1}
    output: "${HIL_OUT}/gpsd.log"
  - name: recorder
    command: [sbnav, component, recorder, --params, launch/hil/params/world_recorder.yaml,
              --set, "output=${HIL_OUT}/mission.mcap", --set, "stats_file=${HIL_OUT}/stats-recorder.json",
              --set, "mission=${HIL_MISSION}"]
    restart: {max_restarts: 0}
    stop_stage: 1
    output: "${HIL_OUT}/recorder.log"
