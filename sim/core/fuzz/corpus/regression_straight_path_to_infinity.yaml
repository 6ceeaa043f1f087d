mission: m
duration_s: 1.048576
dr_period_s: 0.001048576
acoustic: {cycle_s: 1.048576, slot_s: 0}
auvs:
  - {name: a, depth_m: 10, speed_mps: 1, start: {x_m: 1e308}, path: {straight: {heading_deg: 0, length_m: 1e308}}}

