# Malformed: a negative latency.
# expect: sensing.latency | greater than or equal to 0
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
  latency: -0.01
