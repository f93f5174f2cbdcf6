# Malformed: a negative gain.
# expect: guidance.c2 | greater than 0 | (got -2.0)
# line: 8
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient, c2: -2.0}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
