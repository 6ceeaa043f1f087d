# The paper's mission (paper_sim.yaml) in a 0.2 m/s current across the track (east, the AUV
# heads north). The DVL measures through the water for the first 30 min (a deep descent, out of
# bottom lock: "the AUV horizontal drift due to currents can reach several hundred meters"),
# then over ground. The AUV steers by its own DR, so it drifts 360 m east, unaware, in the first
# 30 min; the filters assume the paper's DR model and know nothing of the current.
# Measured, 20 seeds (`sbnav sweep missions/current_drift.yaml --runs 20`, seeds 1-20), median
# RMS / median final error: DR 354 / 389 m; EKF 347 / 356 m; PF 293 / 245 m. The paper's
# filters do not recover the 360 m of the water-track phase: the EKF's innovation gate rejects
# 404 of 432 ranges (median), the PF accepts them but its cloud, spread only by the DR model,
# never reaches the truth. Neither is ever inside its 95 % ellipse.
mission: current_drift
seed: 1
duration_s: 21600
dr_period_s: 0.1
world: per_estimator

current:
  north_mps: 0.0
  east_mps: 0.2

acoustic:
  cycle_s: 50
  sound_speed_true_mps: 1500
  sound_speed_assumed_mps: 1500
  range_sigma_m: 0.0
  range_sigma_fraction: 0.001

auvs:
  - name: auv1
    start: {x_m: 0, y_m: 0, heading_deg: 0}
    depth_m: 500
    speed_mps: 1.0
    path:
      straight: {heading_deg: 0}
    sensors:
      speed_bias_mps: 0.01
      speed_sigma_mps: 0.05
      heading_bias_deg: 0.1
      heading_sigma_deg: 0.5
      depth_sigma_m: 0.0
      dvl:
        track: schedule
        schedule:
          - {t_s: 0, track: water}
          - {t_s: 1800, track: bottom}
    prior:
      error_sigma_m: 0.0   # the dive point is known (GNSS at the surface)
      sigma_m: 1.0

beacons:
  - name: asv1
    depth_m: 1
    max_speed_mps: 4
    start: {x_m: 0, y_m: 500}
    adaptive:
      pattern: circle   # orbit the AUV estimate, see components/beacon_planner/core
      radius_m: 500
      step_deg: 20

# The estimators, each with the models it assumes. What the filters assume about DR errors: the
# sensor biases (0.01 m/s, 0.1 deg) are constant, but a 2-state filter can only model them as
# noise independent from one ranging cycle to the next; with the true values it lags the drift
# and is over-confident (3 % of errors inside its 95 % ellipse). 2.5 times the bias makes it
# consistent (~97 %) and halves the RMS error. DR reports its covariance from the same model.
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001}
    gate_nis: 25
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001}
    particles: 1000
    init: disc
    disc_radius_m: 2
    resample_threshold: 0.5
    estimate: mean
  # The augmented EKF (docs/architecture.md, "Augmented EKF"): the biases are states, so it gets
  # the sensors' true sigmas, no inflation.
  # Both augmented filters take bias priors of 3 times the datasheet biases (0.01 m/s,
  # 0.1 deg): a sensor three times worse than its datasheet is still within 1 sigma
  # (missions/paper_sim_bias3x.yaml, the same settings).
  - name: ekf_aug
    type: ekf_aug
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.1, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001}
    gate_nis: 25
    states:
      speed_bias: {sigma_mps: 0.03}
      heading_bias: {sigma_deg: 0.3}
      # Currents of a few tenths of a m/s. The current moves the estimate only while the DVL
      # tracks the water (it says which it tracks: DvlVelocity.water_track), so the switch to
      # bottom track needs no random walk to follow; this one is constant, as the truth.
      current: {sigma_mps: 0.3}
  # The augmented particle filter (docs/architecture.md, "Augmented particle filter"): full-state
  # particles over the same states as ekf_aug, the same true sensor sigmas.
  - name: pf_aug
    type: pf_aug
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.1, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001}
    particles: 10000
    init: disc
    disc_radius_m: 2
    states:
      speed_bias: {sigma_mps: 0.03}
      heading_bias: {sigma_deg: 0.3}
      current: {sigma_mps: 0.3}
