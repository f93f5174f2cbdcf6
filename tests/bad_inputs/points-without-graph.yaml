# Malformed: explicit points and no edges.
# expect: formation | has no default edges | formation.incidence or formation.edges
# line: 6
name: bad
dimension: 2
formation:
  shape: {points: [[0, 0], [1, 0], [0, 1]]}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
