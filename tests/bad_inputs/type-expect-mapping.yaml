# Malformed: expect as a single mapping instead of a list.
# expect: expect | expected a list of mappings {metric} | (got a mapping)
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
expect: {metric: final.max_speed, below: 1.0}
sim: {duration: 0.1, dt: 0.01}
