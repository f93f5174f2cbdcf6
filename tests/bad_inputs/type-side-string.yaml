# Malformed: a side that is not a number.
# expect: formation.shape.triangle.side | valid number | (got 'one')
# line: 7
name: bad
dimension: 2
formation:
  shape: {triangle: {side: one}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
