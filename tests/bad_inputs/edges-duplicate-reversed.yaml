# Malformed: the same edge twice, once reversed.
# expect: formation.edges[5] | edges 1 and 6 join the same agents (1 and 2) | duplicate edge
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[2, 1], [2, 3], [3, 1], [1, 4], [3, 4], [1, 2]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
