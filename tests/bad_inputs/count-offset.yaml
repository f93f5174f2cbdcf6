# Malformed: an around_shape offset with 2 components in 3D.
# expect: initial.positions.around_shape.offset | needs 3 components (dimension 3), got 2
# line: 19
name: bad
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
initial:
  positions: {around_shape: {sigma: 1, offset: [0, 0]}}
  velocities: {random: {max_speed: 2.0}}
sim: {duration: 0.1, dt: 0.001}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
