name: tetra-estimator
description: >-
  Theorem est on the paper's first experiment: a tetrahedron of side 70 with the mismatches of eq.
  (muex), estimators of eq. (uhat) at the tails. mu_hat converges to mu, the shape to the
  tetrahedron and the speeds to zero (docs/paper.md, slip 1: max |e_k| below 1 % of its start
  from 7.8 s; 7.8-9.6 s over seeds 0-5).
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
initial:
  positions: {uniform: {low: 0, high: 100}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 100.0, dt: 0.001}
expect:
  - {metric: final.mu_hat_error, below: 1.0e-4}
  - {metric: final.max_abs_squared_error, below: 1.0e-4}
  - {metric: final.max_speed, below: 1.0e-5}
  - {metric: final.time_to_1pct, below: 25}
  - {metric: final.within_estimator_bound, equals: true}
