# The AUV's RDI DVL streaming PD6 at 10 Hz, with hil_short's sensor errors.
vehicle: auv1
bind_address: 0.0.0.0
port: 9002
rate_hz: 10
speed_bias_mps: -0.00633
speed_noise_mps: 0.02
heading_bias_deg: -2.5
heading_noise_deg: 0.5
depth_noise_m: 0.05
seed: 7
