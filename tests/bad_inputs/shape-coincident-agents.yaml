# Malformed: two agents at the same point of the desired shape.
# expect: formation.shape.points | agents 1 and 2 coincide in the desired shape
# line: 7
name: bad
dimension: 2
formation:
  shape: {points: [[0, 0], [0, 0], [0, 1]]}
  edges: [[1, 2], [2, 3], [3, 1]]
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
