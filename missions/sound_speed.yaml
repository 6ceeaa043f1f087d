# The paper's mission (paper_sim.yaml) through a sound speed profile shaped like the paper's
# Fig. 6 (profiles/fig6_like.csv, not measured): travel times follow the profile (harmonic mean
# of c along the straight path, 1487.0 m/s between the beacon at 1 m and the AUV at 500 m:
# `sbnav soundspeed profiles/fig6_like.csv --depths 1 500`), the filters convert them with
# 1500 m/s, so every range is 0.87 % long (about 6 m at the usual 700 m slant range).
# Measured, 20 seeds (`sbnav sweep missions/sound_speed.yaml --runs 20`, seeds 1-20), median RMS
# / median final error: DR 127 / 220 m (as paper_sim: DR does not use ranges); EKF 13.0 / 13.9 m;
# PF 11.3 / 18.3 m. The range bias pulls both filters off and they are never consistent (under
# 1 % inside the 95 % ellipse); the EKF's gate rejects 170 of 432 ranges (median).
mission: sound_speed
seed: 1
duration_s: 21600
dr_period_s: 0.1
world: per_estimator

acoustic:
  cycle_s: 50
  sound_speed_profile: profiles/fig6_like.csv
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
      range_scale: {sigma: 0.01}        # no profile: 1 500 m/s known to 1 %, 15 m/s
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
      range_scale: {sigma: 0.01}
  # With the CTD's profile (here the mission's own, as a cast before the dive would give it):
  # each range is corrected by the effective speed of its path, and the range-scale state only
  # takes up what the profile misses, from 1 with a small sigma.
  - name: ekf_aug_ctd
    type: ekf_aug
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.1, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: profiles/fig6_like.csv}
    gate_nis: 25
    states:
      speed_bias: {sigma_mps: 0.03}
      heading_bias: {sigma_deg: 0.3}
      range_scale: {sigma: 0.0005}
