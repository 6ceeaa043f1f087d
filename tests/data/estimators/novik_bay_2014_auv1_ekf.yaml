# The estimators of auv1 in the EKF world of missions/novik_bay_2014.yaml (DR and EKF), as
# `sbnav estimators missions/novik_bay_2014.yaml --vehicle auv1 --world ekf` wrote it: the
# estimator component's test configuration (tests/components/estimator/component/test_estimator_component.cpp).
vehicle: auv1
seed: 1
output_period_s: 5
prior: {x_m: -0.049931438705478184, y_m: -0.097542802853748736, sigma_m: 0.5}
dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.0063299999999999997, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 2.5, random_walk_m2ps: 0}
range_model: {sigma_m: 0.050000000000000003, fraction: 0.0001}
run: [dr, ekf]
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
