name: hexagon-est2
description: >-
  Theorem est2 (kappa = 1) on the paper's hexagon of side 50 with the mismatches of eq. (muhex),
  every edge reversed (-B: the other end estimates) so that Assumption 1 holds (docs/paper.md, slip 2):
  e -> 0 and mu_hat -> mu. Start close to the hexagon (sigma 2): the region of attraction is small.
dimension: 2
formation:
  shape: {paper_hexagon: {side: 50}}
  incidence:   # -B of the paper's printed matrix
    - [-1,  0, -1,  0,  0,  0,  0,  0,  0]
    - [ 1, -1,  0,  0,  0, -1,  0,  0,  0]
    - [ 0,  1,  1, -1, -1,  0,  0,  0,  0]
    - [ 0,  0,  0,  1,  0,  0, -1, -1,  0]
    - [ 0,  0,  0,  0,  1,  1,  1,  0, -1]
    - [ 0,  0,  0,  0,  0,  0,  0,  1,  1]
  mismatch: [-0.043, 0.709, 0.008, -0.119, -0.555, -0.0574, 0.733, 0.185, -0.105]
guidance:
  law: estimator-gain
  kappa: 1.0
initial:
  positions: {around_shape: {sigma: 2.0}}
  velocities: {normal: {sigma: 0.5}}
  seed: 0
sim: {duration: 150.0, dt: 0.001}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
  - {metric: analysis.assumption1.max_real_eigenvalue, near: -0.5, tol: 1.0e-6}
  - {metric: final.max_abs_squared_error, below: 1.0e-6}
  - {metric: final.mu_hat_error, below: 1.0e-6}
  - {metric: final.max_speed, below: 1.0e-6}
