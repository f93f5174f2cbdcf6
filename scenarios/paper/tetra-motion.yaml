name: tetra-motion
description: >-
  Theorem rec (corrected parameters, docs/paper.md, slip 3): a tetrahedron of side 25 climbs along its axis
  while its base spins; steady speeds 11.110 (agents 1-3) and 9.186 (agent 4), the shape exact.
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  incidence:
    - [-1,  0, -1,  1,  0,  0]
    - [ 1,  1,  0,  0,  0,  1]
    - [ 0, -1,  1,  0,  1,  0]
    - [ 0,  0,  0, -1, -1, -1]
guidance:
  law: motion
  c1: 1.0
  c2: 1.0
  motion:
    mu:       [0.40, -0.10, -0.10, -0.45, -0.45, -0.45]
    mu_tilde: [0.10, -0.40, -0.40, -0.15, -0.15, -0.15]
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
plant: ideal
sim: {duration: 100.0, dt: 0.001, integrator: rk4}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
  - {metric: final.speeds[1], near: 11.110, tol: 0.005}
  - {metric: final.speeds[2], near: 11.110, tol: 0.005}
  - {metric: final.speeds[3], near: 9.186, tol: 0.005}
  - {metric: final.max_abs_distance_error, below: 1.0e-3}
  - {metric: final.centroid_speed, near: 9.186, tol: 0.005}
  - {metric: final.angular_speed, near: 0.433, tol: 0.001}
