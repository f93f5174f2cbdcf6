# Malformed: an edge of three agents.
# expect: formation.edges[2] | at most 2 items | tail, head
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[2, 1], [2, 3], [3, 1, 4], [1, 4], [3, 4], [2, 4]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
