name: mixed-fleet
description: >-
  A mixed fleet in one planar formation: the hexagon of hexagon-vessels-est2 with agents 1, 3 and
  5 surface vessels and agents 2, 4 and 6 rigid-body quadrotors holding 3 m of altitude above the
  water. One guidance law (Theorem est2) drives both kinds through their own trackers.
dimension: 2
formation:
  shape: {paper_hexagon: {side: 5.0}}
  incidence:   # -B of the paper's printed matrix
    - [-1,  0, -1,  0,  0,  0,  0,  0,  0]
    - [ 1, -1,  0,  0,  0, -1,  0,  0,  0]
    - [ 0,  1,  1, -1, -1,  0,  0,  0,  0]
    - [ 0,  0,  0,  1,  0,  0, -1, -1,  0]
    - [ 0,  0,  0,  0,  1,  1,  1,  0, -1]
    - [ 0,  0,  0,  0,  0,  0,  0,  1,  1]
  mismatch: [-0.043, 0.709, 0.008, -0.119, -0.555, -0.0574, 0.733, 0.185, -0.105]
guidance: {law: estimator-gain, kappa: 1.0, c1: 0.6, c2: 0.006, rate: 25}
initial:
  positions: {around_shape: {sigma: 0.1}}
  seed: 0
plant:
  - {vehicle: vessel, tracker: fully-actuated, agents: [1, 3, 5]}
  - {vehicle: quadrotor, tracker: geometric, agents: [2, 4, 6], altitude: 3.0}
tracking: {rate: 250}
sim: {duration: 150, dt: 0.004}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.max_speed, below: 0.01}
  - {metric: final.mu_hat_relative_error, below: 0.01}
