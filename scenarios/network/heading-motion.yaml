name: heading-motion
description: >-
  The same compass biases (+5°, -5°) under Theorem rec: climbing at 0.3 m/s while the base spins
  at 0.3 rad/s. The motion terms are not rotation-equivariant: each agent steers along its own
  rotated frame, the prescribed velocities no longer form a rigid motion, and the shape stays
  distorted by about a centimetre, never settling (on a perfect network the same run holds it to
  1e-12 m; see heading-gradient for the gradient law under the same errors).
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance:
  law: motion
  c1: 2.0
  c2: 0.5
  motion: {velocity: [0, 0, 0.3], angular_velocity: [0, 0, 0.3]}
sensing: {heading_error: [0.0873, -0.0873, 0.0873, -0.0873]}
initial:
  positions: {around_shape: {sigma: 0.1, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, above: 0.005}
  - {metric: final.centroid_speed, above: 0.2}
