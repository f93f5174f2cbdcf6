# Malformed: an override for an edge the graph does not have.
# expect: sensing.edges.1-9 | there is no edge '1-9'
# line: 14
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
initial:
  positions: {around_shape: {sigma: 0.2}}
sim: {duration: 0.1, dt: 0.002}
sensing:
  edges:
    1-9: {dropout: 0.1}
