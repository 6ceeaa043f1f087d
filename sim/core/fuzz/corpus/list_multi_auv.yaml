# Three AUVs survey parallel lawnmower lines 150 m apart and share one ASV beacon. The beacon
# ranges to each AUV in its own time slot (10 s apart in a 30 s cycle) and orbits the centroid
# of their EKF estimates. One shared world: every estimator sees the same ranges.
mission: multi_auv
seed: 1
duration_s: 7200
dr_period_s: 0.1
world: shared
guide: ekf

acoustic:
  cycle_s: 30
  slot_s: 10
  range_sigma_m: 0.1
  range_sigma_fraction: 0.001
  lost_fraction: 0.05

auvs:
  - name: auv1
    start: {x_m: 0, y_m: -150, heading_deg: 0}
    depth_m: 150
    speed_mps: 1.2
    path: {lawnmower: {heading_deg: 0, leg_length_m: 1500, spacing_m: 450, legs: 4, side: right}}
    sensors: {speed_bias_mps: 0.015, speed_sigma_mps: 0.05, heading_bias_deg: 0.3, heading_sigma_deg: 0.5}
    prior: {error_sigma_m: 1, sigma_m: 1}
  - name: auv2
    start: {x_m: 0, y_m: 0, heading_deg: 0}
    depth_m: 170
    speed_mps: 1.2
    path: {lawnmower: {heading_deg: 0, leg_length_m: 1500, spacing_m: 450, legs: 4, side: right}}
    sensors: {speed_bias_mps: -0.01, speed_sigma_mps: 0.05, heading_bias_deg: -0.4, heading_sigma_deg: 0.5}
    prior: {error_sigma_m: 1, sigma_m: 1}
  - name: auv3
    start: {x_m: 0, y_m: 150, heading_deg: 0}
    depth_m: 190
    speed_mps: 1.2
    path: {lawnmower: {heading_deg: 0, leg_length_m: 1500, spacing_m: 450, legs: 4, side: right}}
    sensors: {speed_bias_mps: 0.02, speed_sigma_mps: 0.05, heading_bias_deg: 0.2, heading_sigma_deg: 0.5}
    prior: {error_sigma_m: 1, sigma_m: 1}

beacons:
  - name: asv1
    depth_m: 1
    max_speed_mps: 4
    start: {x_m: 0, y_m: 400}
    adaptive: {pattern: circle, radius_m: 350, step_deg: 25}

# The estimators, each with the DR model it assumes; without a range model of their own the
# filters assume the channel's noise.
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.05, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 1.0}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.05, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 1.0}
    gate_nis: 25
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.05, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 1.0}
    particles: 1000
    init: disc
    disc_radius_m: 2
