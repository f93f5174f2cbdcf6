name: tetra-estimator-printed-sign
description: >-
  Theorem est with the estimator sign of the proof's eq. (Vest), d(mu_hat_k)/dt = +z_kᵀ v_tail,
  instead of eq. (uhat)'s minus sign (docs/paper.md, slip 1). The run blows up within seconds: the testbed
  stops it as diverged and says when and where.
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
  law: estimator-velocity
  estimator_sign: 1
initial:
  positions: {uniform: {low: 0, high: 100}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 20.0, dt: 0.001, max_speed: 1.0e5}
expect:
  - {metric: status, equals: diverged}
  - {metric: failure.time, below: 5.0}
