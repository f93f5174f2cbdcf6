name: heading-gradient
description: >-
  Compass biases of +5° and -5° (agents 1, 3 and 2, 4): each agent sees its neighbours rotated by
  its own error. The gradient terms are rotation-equivariant: an agent's rotated gradient
  vanishes exactly where the true one does, so the shape still converges exactly and the
  formation stops. Compare heading-motion, where the same errors distort a moving formation.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
sensing: {heading_error: [0.0873, -0.0873, 0.0873, -0.0873]}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 1.0e-6}
  - {metric: final.max_speed, below: 1.0e-6}
