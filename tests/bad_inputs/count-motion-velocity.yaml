# Malformed: a 2-component velocity in 3D.
# expect: guidance.motion.velocity | needs 3 components (dimension 3), got 2
# line: 16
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
    velocity: [0, 9.18559]
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
sim: {duration: 0.1, dt: 0.001}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
