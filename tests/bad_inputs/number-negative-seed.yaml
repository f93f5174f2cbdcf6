# Malformed: a negative seed.
# expect: initial.seed | a seed is a non-negative integer, got -1
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
  seed: -1
sim: {duration: 0.1, dt: 0.01}
