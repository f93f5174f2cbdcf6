name: ideal-1000
description: >-
  Scale: 1000 ideal double integrators in a random minimally rigid 3D framework (tetrahedral
  insertion, 2994 edges, side 1) under the gradient law, started 5% off the shape (distance errors up to about 0.15). The compiled
  ideal plant keeps the cost per agent-step flat; the shape converges.
dimension: 3
formation:
  shape: {random: {agents: 1000, side: 1.0, seed: 0}}
guidance: {law: gradient, c1: 1.0, c2: 4.0}
initial:
  positions: {around_shape: {sigma: 0.05}}
  seed: 0
sim: {duration: 60.0, dt: 0.01}
record: {every: 20}   # 300 samples: decimated, the recording stays small
expect:
  - {metric: final.time_to_1pct, below: 55}
  - {metric: final.max_abs_distance_error, below: 5.0e-3}   # from about 0.15 at the start
  - {metric: final.max_speed, below: 1.0e-3}
