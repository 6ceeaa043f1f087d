mission: m
duration_s: 1.048576
dr_period_s: 0.001048576
acoustic: {cycle_s: 1.048576, blackouts: [{start_s: 1e300, end_s: 1e301}]}
auvs:
  - {name: a, depth_m: 10, speed_mps: 1,  path: {straight: {}}}

