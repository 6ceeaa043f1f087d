# The estimators of auv1 on missions/sound_speed.yaml when a CTD (or the mission's file) gives
# the sound speed profile: the example of docs/architecture.md, "Sound speed". Read by
# tests/test_sound_speed_correction.cpp.
#
# - ekf: the paper's filter, its ranges corrected with the profile from the start (the file)
#   and by every SoundSpeedProfile from a CTD from its stamp on.
# - ekf_aug: the augmented filter. Given the profile, the ranges it sees are already corrected,
#   so what is left of the range scale k (true / assumed effective speed) is the profile's own
#   error: k starts at exactly 1 with a small sigma, 0.0005 (0.75 m/s at 1500 m/s: a CTD's
#   accuracy plus the interpolation between its points), instead of the ~0.01 (15 m/s) a
#   filter needs that only knows the modem's setting.
vehicle: auv1
seed: 1
output_period_s: 50
prior: {x_m: 0, y_m: 0, sigma_m: 1}
run: [ekf, ekf_aug]
estimators:
  - name: ekf
    type: ekf
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}
    range_model:
      sigma_m: 0.0
      fraction: 0.001
      sound_speed_assumed_mps: 1500        # the modem's setting: the ranges are 1500 m/s * travel time
      sound_speed_profile: ../../../missions/profiles/fig6_like.csv   # or a list, or `ctd`
    gate_nis: 25
  - name: ekf_aug
    type: ekf_aug
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.1, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: ctd}
    states:
      speed_bias: {sigma_mps: 0.01}
      heading_bias: {sigma_deg: 0.1}
      range_scale: {sigma: 0.0005, random_walk_per_sqrt_s: 0, initial: 1}
