# Malformed: a step longer than the run.
# expect: sim | dt (1.0) must not exceed duration (0.1)
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 1.0}
