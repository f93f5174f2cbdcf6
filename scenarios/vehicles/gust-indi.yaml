name: gust-indi
description: >-
  A 6 m/s wind gust (2 s to 8 s) on a tetrahedron of point-mass quadrotors holding station under
  Theorem est. Incremental (INDI) tracking measures the acceleration and cancels the unmodelled
  drag: the formation stays where the ideal twin is and the shape holds. Compare gust-inversion.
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
plant: {vehicle: point-mass, tracker: indi}
tracking: {rate: 500}
wind:
  gusts: [{start: 2.0, duration: 6.0, velocity: [6.0, 0.0, 0.0]}]
sim: {duration: 20, dt: 0.002}
expect:
  - {metric: tracking.max_gap_to_ideal, below: 0.05}
  - {metric: final.max_error_norm, below: 0.05}    # ||e|| in m², over the whole run
  - {metric: final.max_abs_distance_error, below: 0.005}
