mission: m
duration_s: 600
acoustic: {cycle_s: 10, slot_s: 2, multipath_extra_m: [5, 1], blackouts: [{start_s: 5, end_s: 3}]}
auvs:
  - {name: a, depth_m: 10, speed_mps: 1, path: {lawnmower: {leg_length_m: 100, spacing_m: 20, legs: 3, side: left}}}
beacons:
  - {name: b, max_speed_mps: 1, serves: [a], rigid: {orbit: {radius_m: 100, period_s: 60}}}
