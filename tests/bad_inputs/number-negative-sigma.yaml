# Malformed: a negative standard deviation.
# expect: initial.positions.around_shape.sigma | greater than or equal to 0 | (got -0.1)
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: -0.1}}
sim: {duration: 0.1, dt: 0.01}
