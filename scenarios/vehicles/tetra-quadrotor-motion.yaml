name: tetra-quadrotor-motion
description: >-
  Theorem rec on rigid-body quadrotors: a tetrahedron of side 2 m climbs at 0.3 m/s while its
  base spins at 0.3 rad/s, the motion parameters designed by least norm. The steady speeds match
  the design (0.3 m/s for the top, 0.458 m/s for the base) within 2% and the shape holds.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance:
  law: motion
  c1: 2.0
  c2: 0.5
  rate: 100
  motion: {velocity: [0, 0, 0.3], angular_velocity: [0, 0, 0.3]}
initial:
  positions: {around_shape: {sigma: 0.1, offset: [0, 0, 2]}}
  seed: 0
plant: {vehicle: quadrotor, tracker: geometric}
tracking: {rate: 500}
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: final.speeds[0], near: 0.4583, tol: 0.0092}
  - {metric: final.speeds[1], near: 0.4583, tol: 0.0092}
  - {metric: final.speeds[2], near: 0.4583, tol: 0.0092}
  - {metric: final.speeds[3], near: 0.3, tol: 0.006}
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.angular_speed, near: 0.3, tol: 0.006}
