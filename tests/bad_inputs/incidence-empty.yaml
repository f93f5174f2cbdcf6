# Malformed: an empty incidence matrix.
# expect: formation.incidence | the incidence matrix is empty | one row per agent (4)
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}
  incidence: []
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
