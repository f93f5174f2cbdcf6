name: tetra-mismatch
description: >-
  The gradient law with mismatches (eq. umu), no estimator: the tetrahedron of side 70 settles to
  a distorted shape that moves for ever, a rigid motion at constant speeds (Section III).
dimension: 3
formation:
  shape: {tetrahedron: {side: 70}}
  incidence:
    - [-1,  0, -1,  1,  0,  0]
    - [ 1,  1,  0,  0,  0,  1]
    - [ 0, -1,  1,  0,  1,  0]
    - [ 0,  0,  0, -1, -1, -1]
  mismatch: [12.14, -41.12, -16.64, -5.91, 0.45, 18.41]
guidance:
  law: gradient
initial:
  positions: {uniform: {low: 0, high: 100}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 100.0, dt: 0.001}
expect:
  - {metric: final.max_abs_squared_error, above: 1.0}
  - {metric: final.max_speed, above: 0.1}
  - {metric: final.steady.speed_change, below: 1.0e-4}
  - {metric: final.steady.squared_error_change, below: 1.0e-4}
  - {metric: final.rigid_motion_residual, below: 1.0e-2}   # RMS, against speeds of about 1000
