# Malformed: an angular velocity that is a word.
# expect: guidance.motion.angular_velocity | expected a number or a list of numbers | (got 'fast')
# line: 17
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
    velocity: [0, 0, 9.18559]
    angular_velocity: fast
initial:
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
sim: {duration: 0.1, dt: 0.001}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
