# Hardware in the loop, short: the Novik Bay setting (shallow water, 5 s ranging cycle) for
# 150 s of real time, run by scripts/hil-run. The simulator only moves the vehicles; the AUV's
# sensors are a PD6 emulator, the modems an EvoLogics emulator, the ASV's GNSS a real gpsd
# reading an NMEA emulator. The ASV and the AUV each run in a network namespace of their own,
# with only their devices reachable (launch/hil/). The same file run by `sbnav sim` /
# `sbnav sweep` gives the accuracy the HIL run is held to: the device emulators in
# launch/hil/params/ carry this file's sensor and channel errors.
mission: hil_short
seed: 7
duration_s: 150
dr_period_s: 0.1
world: shared        # both filters in one estimator, as on the vehicle

acoustic:
  cycle_s: 5
  sound_speed_true_mps: 1490
  sound_speed_assumed_mps: 1490.5
  range_sigma_m: 0.05
  range_sigma_fraction: 0.0
  lost_fraction: 0.10
  multipath_fraction: 0.03
  multipath_extra_m: [1, 30]
  max_range_m: 400

auvs:
  - name: auv1
    start: {x_m: 0, y_m: 0, heading_deg: 0}
    depth_m: 3
    speed_mps: 1.0
    path:
      straight: {heading_deg: 0}
    sensors:
      speed_bias_mps: -0.00633
      speed_sigma_mps: 0.02
      heading_bias_deg: -2.5
      heading_sigma_deg: 0.5
      depth_sigma_m: 0.05
    prior:
      error_sigma_m: 0.05
      sigma_m: 0.5

beacons:
  - name: asv1
    depth_m: 1.5
    max_speed_mps: 4
    gnss_sigma_m: 0.02
    rigid:   # a fixed orbit over the AUV's run: no estimate is needed to steer it
      orbit: {x_m: 75, y_m: 0, radius_m: 60, period_s: 120}

# The estimators, each with the models it assumes (the same for all three here).
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.05, fraction: 0.0}
    gate_nis: 16
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.05, fraction: 0.0}
    particles: 1000
    init: disc
    disc_radius_m: 1
    outlier_prob: 0.05
    outlier_span_m: 400
