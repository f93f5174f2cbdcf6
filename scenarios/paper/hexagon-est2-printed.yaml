name: hexagon-est2-printed
description: >-
  Theorem est2 on the hexagon with the incidence matrix as printed: Assumption 1 fails (F has an
  eigenvalue at 0, docs/paper.md, slip 2) and the estimator stops with residual errors of several units² on
  edges 3-5, 2-5 and 4-5: neither the shape nor the estimates converge to the right values.
dimension: 2
formation:
  shape: {paper_hexagon: {side: 50}}
  incidence:
    - [ 1,  0,  1,  0,  0,  0,  0,  0,  0]
    - [-1,  1,  0,  0,  0,  1,  0,  0,  0]
    - [ 0, -1, -1,  1,  1,  0,  0,  0,  0]
    - [ 0,  0,  0, -1,  0,  0,  1,  1,  0]
    - [ 0,  0,  0,  0, -1, -1, -1,  0,  1]
    - [ 0,  0,  0,  0,  0,  0,  0, -1, -1]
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
  - {metric: analysis.assumption1.hurwitz, equals: false}
  - {metric: analysis.assumption1.max_real_eigenvalue, above: -1.0e-9}
  - {metric: final.max_abs_squared_error, above: 0.1}
  - {metric: final.mu_hat_error, above: 0.1}
