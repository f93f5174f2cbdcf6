name: gust-inversion
description: >-
  The same gust as gust-indi, tracked by plain model inversion, which compensates only the drag it
  knows (still air): the unmodelled wind force pushes the formation downwind, away from the ideal
  twin, and the velocity-driven estimators, which read that drift as a mismatch, distort the shape.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]
guidance:
  law: estimator-velocity
  c1: 2.0
  c2: 0.5
  rate: 100
  mu_hat0: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]   # calibrated: the formation starts at rest in shape
initial:
  positions: {around_shape: {sigma: 0.0, offset: [0, 0, 2]}}
  seed: 0
plant: {vehicle: point-mass, tracker: inversion}
tracking: {rate: 500}
wind:
  gusts: [{start: 2.0, duration: 6.0, velocity: [6.0, 0.0, 0.0]}]
sim: {duration: 20, dt: 0.002}
expect:
  - {metric: tracking.max_gap_to_ideal, above: 0.5}
  - {metric: final.max_error_norm, above: 0.5}     # ||e|| in m², over the whole run
