# Malformed: an edge from an agent to itself.
# expect: formation.edges[5] | edge 6 joins agent 2 to itself
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[2, 1], [2, 3], [3, 1], [1, 4], [3, 4], [2, 2]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
