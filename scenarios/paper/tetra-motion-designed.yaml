name: tetra-motion-designed
description: >-
  Theorem rec with the motion designed, not given: least-norm (mu, mu_tilde) for a centroid
  velocity 0.45 h = 9.186 along the axis and a spin of 0.433 rad/s about it (body frame). The design
  reproduces the corrected parameters of docs/paper.md, slip 3.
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
  motion: {velocity: [0, 0, 9.18559], angular_velocity: [0, 0, 0.4330127]}
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
  seed: 0
sim: {duration: 100.0, dt: 0.001}
expect:
  - {metric: analysis.predicted_motion.mu[0], near: 0.40, tol: 1.0e-6}
  - {metric: analysis.predicted_motion.mu_tilde[1], near: -0.40, tol: 1.0e-6}
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
  - {metric: final.speeds[3], near: 9.186, tol: 0.005}
  - {metric: final.max_abs_distance_error, below: 1.0e-3}
