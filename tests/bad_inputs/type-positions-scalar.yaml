# Malformed: initial positions given as a number.
# expect: initial.positions | expected a list of [ x, y(, z) ] rows, {uniform: {low, high}} or {around_shape: {sigma}} | (got 5)
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: 5
sim: {duration: 0.1, dt: 0.01}
