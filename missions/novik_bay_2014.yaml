# An analogue of the sea trial of Dubrovin & Scherbatyuk (2016), section 4: Novik Bay,
# 20 October 2014, run 1. Shallow water: AUV at 2-5 m, the beacon's antenna at 1.5 m, slant
# ranges under 150 m, a ~935 m run; up to 15 % of ranging cycles faulty.
# The DR errors are set so that DR ends where the paper's does relative to the DGPS truth:
# truth (934.57, -11.26) m, DR (927.26, -51.70) m, so DR is off by (7.31, 40.44) m:
# heading bias -2.5 deg (a compass error) and speed bias -0.63 % of 1 m/s.
mission: novik_bay_2014
seed: 1
duration_s: 935
dr_period_s: 0.1
world: per_estimator

acoustic:
  cycle_s: 5
  sound_speed_true_mps: 1490     # from the CTD profile (the paper's Fig. 6)
  sound_speed_assumed_mps: 1490.5
  range_sigma_m: 0.05            # "no more than 10 cm for 1 km distances and less"
  range_sigma_fraction: 0.0001
  lost_fraction: 0.10
  false_fraction: 0.02
  multipath_fraction: 0.03
  multipath_extra_m: [1, 30]
  max_range_m: 400

auvs:
  - name: auv1
    start: {x_m: 0, y_m: 0, heading_deg: -0.69}
    depth_m: 2
    speed_mps: 1.0
    depth_rate_mps: 0.2
    path:
      waypoints:
        - {x_m: 450, y_m: -5.4, depth_m: 5}
        - {x_m: 934.57, y_m: -11.26, depth_m: 3}
        - {x_m: 2000, y_m: -24.1, depth_m: 3}
    sensors:
      speed_bias_mps: -0.00633
      speed_sigma_mps: 0.02
      heading_bias_deg: -2.5
      heading_sigma_deg: 0.5
      depth_sigma_m: 0.05
    prior:
      error_sigma_m: 0.05   # RTK DGPS at the dive point
      sigma_m: 0.5

beacons:
  - name: asv1
    depth_m: 1.5
    max_speed_mps: 3
    start: {x_m: 0, y_m: 60}
    gnss_sigma_m: 0.02      # Trimble SPS 855 in RTK mode
    adaptive:
      pattern: circle
      radius_m: 60
      step_deg: 20

# The estimators, each with the models it assumes (the same for all three here).
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.05, fraction: 0.0001}
    gate_nis: 16
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.05, fraction: 0.0001}
    particles: 1000
    init: disc
    disc_radius_m: 1
    outlier_prob: 0.05
    outlier_span_m: 400
