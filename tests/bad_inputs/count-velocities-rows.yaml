# Malformed: velocities for two agents of three.
# expect: initial.velocities | needs one row per agent (3), got 2
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
  velocities: [[0, 0], [0, 0]]
sim: {duration: 0.1, dt: 0.01}
