# The AUV's initial position is unknown by several hundred metres (a long dive through a
# current, no GNSS fix at the dive point). The prior is 360 m off the truth. The particle filter
# starts from a ring around the beacon at the first range (the paper's initialisation (a));
# the EKF starts from the prior with a matching 400 m sigma.
# The ASV circles the area where the AUV is believed to be (a rigid path) while the AUV
# runs a survey box.
mission: unknown_start
seed: 1
duration_s: 3600
dr_period_s: 0.1
world: shared
guide: pf

acoustic:
  cycle_s: 20
  range_sigma_m: 0.1
  range_sigma_fraction: 0.001

auvs:
  - name: auv1
    start: {x_m: 0, y_m: 0, heading_deg: 45}
    depth_m: 100
    speed_mps: 1.0
    path:   # a survey box inside the ASV's orbit, twice round
      waypoints:
        - {x_m: 500, y_m: 500}
        - {x_m: 500, y_m: 0}
        - {x_m: 0, y_m: 0}
        - {x_m: 0, y_m: 500}
        - {x_m: 500, y_m: 500}
        - {x_m: 500, y_m: 0}
        - {x_m: 0, y_m: 0}
        - {x_m: 0, y_m: 500}
    sensors:
      speed_bias_mps: 0.01
      speed_sigma_mps: 0.05
      heading_bias_deg: 0.3
      heading_sigma_deg: 0.5
    prior:
      offset: {x_m: 300, y_m: 200}
      sigma_m: 400

beacons:
  - name: asv1
    depth_m: 1
    max_speed_mps: 4
    rigid:
      orbit: {x_m: 300, y_m: 200, radius_m: 500, period_s: 1000}

# The estimators, each with the DR model it assumes; without a range model of their own the
# filters assume the channel's noise.
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.75}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.75}
    gate_nis: 0
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.75}
    particles: 1000
    init: ring
    sigma_floor_m: 1.0
