# Malformed: a flow mapping that is never closed.
# expect: invalid YAML | expected ',' or '}' | flow mapping started on line
# line: 12
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01
record: {every: 1}
