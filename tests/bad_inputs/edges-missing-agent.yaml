# Malformed: an edge to agent 5 of 4.
# expect: formation.edges[5] | edge 6 [2, 5] names agent 5, but the shape has 4 agents
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[2, 1], [2, 3], [3, 1], [1, 4], [3, 4], [2, 5]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
