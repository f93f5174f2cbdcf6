name: hexagon-vessels-est2
description: >-
  Theorem est2 on six surface vessels in the paper's hexagon (side 5 m) with every edge reversed
  so that Assumption 1 holds (docs/paper.md, slip 2). The estimators remove the mismatches: the hexagon forms and holds
  and the vessels stop, although their trackers invert a nominal model, not the identified hull.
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
guidance: {law: estimator-gain, kappa: 1.0, c1: 0.6, c2: 0.006, rate: 20}
initial:
  positions: {around_shape: {sigma: 0.1}}
  seed: 0
plant: {vehicle: vessel, tracker: fully-actuated}
tracking: {rate: 100}
sim: {duration: 200, dt: 0.01}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.max_speed, below: 0.01}
  - {metric: final.mu_hat_relative_error, below: 0.01}
