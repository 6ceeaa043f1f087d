mission: m
duration_s: 2592000
acoustic: {cycle_s: 10}
auvs: [{name: a, depth_m: 1, speed_mps: 1, path: {straight: {}}}]
beacons:
  - {name: b1, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b2, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b3, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b4, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b5, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b6, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b7, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b8, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b9, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b10, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b11, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b12, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b13, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b14, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b15, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
  - {name: b16, rigid: {orbit: {x_m: 1e8, radius_m: 1e8, period_s: 1e9}}}
