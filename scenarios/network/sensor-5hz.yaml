name: sensor-5hz
description: >-
  A 5 Hz relative-position sensor under guidance evaluated every step: each agent acts on
  measurements up to 0.2 s old (0.1 s on average) while damping with its own velocity at every
  step. The gradient law still brings the tetrahedron to its shape and to rest; the held
  measurements show as a staircase in the recorded neighbour positions of agent 1.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
sensing: {rate: 5}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: network.mean_age, near: 0.099, tol: 0.002}
  - {metric: network.max_age, near: 0.198, tol: 1.0e-9}
  - {metric: final.max_abs_distance_error, below: 1.0e-4}
  - {metric: final.max_speed, below: 1.0e-4}
