# Malformed: dimension spelled out.
# expect: dimension | 2 or 3 | (got 'three')
# line: 5
name: bad
dimension: three
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
