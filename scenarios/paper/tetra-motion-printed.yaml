name: tetra-motion-printed
description: >-
  Theorem rec with the rotation parameters as printed in eq. (mumot), s_w [1 1 1 0 0 0] for mu and
  mu_tilde: they lie outside the space W for this incidence matrix (docs/paper.md, slip 3), so the
  tetrahedron is distorted and the speeds are not the designed ones (about 7.73, 13.09, 10.70, 8.26).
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
    # s_v [1 1 1 -3 -3 -3] + s_w [1 1 1 0 0 0] and -s_v [1 ... 1] + s_w [1 1 1 0 0 0], s_v = 0.15, s_w = 0.25
    mu:       [0.40, 0.40, 0.40, -0.45, -0.45, -0.45]
    mu_tilde: [0.10, 0.10, 0.10, -0.15, -0.15, -0.15]
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 100.0, dt: 0.001}
expect:
  - {metric: final.max_abs_squared_error, above: 0.1}
  - {metric: final.speeds[0], near: 7.73, tol: 0.02}
  - {metric: final.speeds[1], near: 13.09, tol: 0.02}
  - {metric: final.speeds[2], near: 10.70, tol: 0.02}
  - {metric: final.speeds[3], near: 8.26, tol: 0.02}
