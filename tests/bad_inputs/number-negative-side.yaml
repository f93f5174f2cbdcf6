# Malformed: a negative side.
# expect: formation.shape.triangle.side | greater than 0 | (got -1.0)
# line: 7
name: bad
dimension: 2
formation:
  shape: {triangle: {side: -1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
