# Malformed: a triangle in a 3D scenario.
# expect: dimension | a triangle is 2-dimensional but the scenario's dimension is 3
# line: 5
name: bad
dimension: 3
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
