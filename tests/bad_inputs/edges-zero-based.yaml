# Malformed: agents numbered from 0.
# expect: formation.edges[0] | names agent 0 | agents are numbered from 1
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[0, 1], [2, 3], [3, 1], [1, 4], [3, 4], [2, 4]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
