# The estimators of auv1 (launch/auv.yaml): the Novik Bay trial's models and filters
# (missions/novik_bay_2014.yaml), DR, EKF and PF in one process. The schema is
# est::VehicleEstimators (components/estimator/core/include/sbnav/estimator/estimator_set.hpp);
# `sbnav estimators MISSION --vehicle V` writes one from a mission.
vehicle: auv1
seed: 1                   # the PF's random stream
output_period_s: 5        # the ranging cycle: an estimate of every estimator every 5 s
prior: {x_m: 0, y_m: 0, sigma_m: 0.5}   # the dive point, at the datum (GNSS fix before diving)
# What an entry without models of its own assumes: the sensors' and the modem's specification.
dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.0063, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 2.5}
range_model: {sigma_m: 0.05, fraction: 0.0001}
# The filters assume more bias than the sensors' specification: a 2-state filter can only treat a
# constant bias as noise between ranging cycles (docs/architecture.md).
estimators:
  - name: dr
    type: dr
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0}
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0}
    gate_nis: 16
  - name: pf
    type: pf
    dr_model: {speed_sigma_mps: 0.02, speed_bias_sigma_mps: 0.015, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 3.0}
    particles: 1000
    init: disc
    disc_radius_m: 1
    outlier_prob: 0.05
    outlier_span_m: 400
