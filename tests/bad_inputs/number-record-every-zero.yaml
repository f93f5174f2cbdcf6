# Malformed: record every 0 steps.
# expect: record.every | greater than or equal to 1 | (got 0)
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
record: {every: 0}
sim: {duration: 0.1, dt: 0.01}
