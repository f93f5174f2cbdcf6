# Malformed: a polygon of two sides.
# expect: formation.shape.polygon.sides | greater than or equal to 3 | (got 2)
# line: 7
name: bad
dimension: 2
formation:
  shape: {polygon: {sides: 2, side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
