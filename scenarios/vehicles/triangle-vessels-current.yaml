name: triangle-vessels-current
description: >-
  triangle-vessels-est2 in a steady water current of 5.4 cm/s (world.current). The trackers' nominal
  model knows no current, so the hydrodynamic drag of the moving water is an unmodelled force, the
  same on every hull: the shape still converges and the estimators still remove the mismatches,
  but the formation as a whole is carried downstream at about 2 mm/s, where the guidance's
  velocity damping balances the drag.
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
  mismatch: [0.10, -0.20, 0.15]
guidance: {law: estimator-gain, kappa: 1.0, c1: 0.8, c2: 0.02, rate: 20}
initial:
  positions: {around_shape: {sigma: 0.15}}
  seed: 0
plant: {vehicle: vessel, tracker: fully-actuated}
world: {current: [0.05, 0.02]}
tracking: {rate: 100}
sim: {duration: 120, dt: 0.01}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.mu_hat_relative_error, below: 0.01}
  - {metric: final.max_speed, above: 0.001}   # carried by the current ...
  - {metric: final.max_speed, below: 0.005}   # ... slowly
