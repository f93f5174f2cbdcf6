# Malformed: a dropout probability of 1 (nothing would ever arrive).
# expect: sensing.dropout | less than 1
# line: 13
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
initial:
  positions: {around_shape: {sigma: 0.2}}
sim: {duration: 0.1, dt: 0.002}
sensing:
  dropout: 1.0
