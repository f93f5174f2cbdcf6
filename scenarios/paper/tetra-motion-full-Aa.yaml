name: tetra-motion-full-Aa
description: >-
  Theorem rec with A_a = A_v Bᵀ A_v exactly as printed (acceleration_term full, not distributed:
  docs/paper.md, slip 4). For the tetrahedron the distributed equivalent is exact, so the motion is the same:
  speeds 11.110 and 9.186, distances 25.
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
  motion:
    mu:       [0.40, -0.10, -0.10, -0.45, -0.45, -0.45]
    mu_tilde: [0.10, -0.40, -0.40, -0.15, -0.15, -0.15]
    acceleration_term: full
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 100.0, dt: 0.001}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
  - {metric: final.speeds[3], near: 9.186, tol: 0.005}
  - {metric: final.max_abs_distance_error, below: 1.0e-3}
