# Malformed: a tetrahedron with one edge missing.
# expect: formation.edges | not infinitesimally rigid | 5 edges | need at least 6 | allow_flexible: true
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  edges: [[2, 1], [2, 3], [3, 1], [1, 4], [3, 4]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
