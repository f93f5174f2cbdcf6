# Malformed: a negative relative-velocity noise on one edge.
# expect: sensing.edges.2-1.relative_velocity_noise | greater than or equal to 0
# line: 15
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
initial:
  positions: {around_shape: {sigma: 0.2}}
sim: {duration: 0.1, dt: 0.002}
sensing:
  latency: 0.01
  edges:
    "2-1": {relative_velocity_noise: -0.01}
