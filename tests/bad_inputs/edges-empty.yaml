# Malformed: an empty edge list.
# expect: formation.edges | the list is empty | pairs such as [2, 1]
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: []
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
