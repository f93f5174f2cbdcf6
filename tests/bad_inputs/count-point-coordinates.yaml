# Malformed: a shape point with two coordinates in 3D.
# expect: formation.shape.points[2] | point 3 has 2 coordinates but the dimension is 3
# line: 11
name: bad
dimension: 3
formation:
  shape:
    points:
      - [0, 0, 0]
      - [1, 0, 0]
      - [0, 1]
      - [0, 0, 1]
  edges: [[2, 1], [2, 3], [3, 1], [1, 4], [3, 4], [2, 4]]
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 50}}
sim: {duration: 0.1, dt: 0.001}
