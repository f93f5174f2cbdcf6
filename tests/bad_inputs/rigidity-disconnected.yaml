# Malformed: two separate pairs of agents.
# expect: formation.edges | disconnected | allow_flexible: true
# line: 8
name: bad
dimension: 2
formation:
  shape: {points: [[0, 0], [1, 0], [0, 1], [1, 1]]}
  edges: [[1, 2], [3, 4]]
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
