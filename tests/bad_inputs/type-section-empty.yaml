# Malformed: sim: with nothing under it.
# expect: sim | expected a mapping with duration (required), dt | (got null)
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim:
