name: range-loses-edge
description: >-
  A sensing range of 3 m on a square with both diagonals (side 2 m, one edge more than rigidity
  needs). Agent 4 starts 3.05 m from agent 1: edge 4-1 is out of range and lost to both its ends
  (the summary's network.lost_edges says when and to which agent). The other five edges, still a
  rigid graph, pull agent 4 into place, the edge comes back in range after a fraction of a second
  and the square converges exactly.
dimension: 2
formation:
  shape: {square: {side: 2.0, diagonal: true}}
  edges: [[1, 2], [2, 3], [3, 4], [4, 1], [1, 3], [2, 4]]
guidance: {law: gradient, c1: 2.0, c2: 0.5}
sensing: {range: 3.0}
initial:
  positions: [[0, 0], [2, 0], [2, 2], [1.2, 2.8]]
  velocities: zero
  seed: 0
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: network.lost_edges[0].edge, equals: "4-1"}
  - {metric: network.lost_edges[0].event, equals: lost}
  - {metric: network.lost_edges[1].edge, equals: "4-1"}
  - {metric: network.lost_edges[2].event, equals: back in range}
  - {metric: network.lost_edges[2].time, below: 2.0}
  - {metric: final.max_abs_distance_error, below: 1.0e-6}
