# Malformed: a key indented one space less than its siblings.
# expect: invalid YAML | column 2 | check the indentation of this line
# line: 15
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
  positions: {uniform: {low: 0, high: 50}}
  velocities: {random: {max_speed: 2.0}}
sim: {duration: 0.1, dt: 0.001}
expect:
  - {metric: final.speeds[0], near: 11.110, tol: 0.005}
