mission: &n [x, {y: z}]
seed: -1
duration_s: 1e400
dr_period_s: .nan
world: [a, b]
? [a, b]
: c
acoustic: {cycle_s: "10", {k: v}: 1}
auvs:
  - name: a
    depth_m: 0x10
    speed_mps: .inf
    path: {waypoints: [{x_m: 1, y_m: 2}, *n, ~]}
beacons:
  - {name: b, serves: [a, [a], {b: c}], rigid: {points: [{t_s: 1, x_m: 0, y_m: 0}, {t_s: 1, x_m: 1, y_m: 1}]}}
estimators: {pf: {particles: 99999999999999999999, init: ring}, ekf: {enabled: maybe}, range_model: {sigma_m: 0, fraction: 0}}
