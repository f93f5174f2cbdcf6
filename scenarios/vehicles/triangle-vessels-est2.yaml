name: triangle-vessels-est2
description: >-
  Theorem est2 on surface vessels (fully actuated: the identified 3-DOF model of a 1:70 supply-ship
  model, driven by four lagged thrusters; the trackers invert a simpler nominal model, not the
  hull): an equilateral triangle of side 4 m with mismatched distances. The estimators of the tails
  (kappa 1) remove the mismatches: the shape converges and the vessels stop.
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
  mismatch: [0.10, -0.20, 0.15]
guidance: {law: estimator-gain, kappa: 1.0, c1: 0.8, c2: 0.02, rate: 20}
initial:
  positions: {around_shape: {sigma: 0.15}}
  seed: 0
plant: {vehicle: vessel, tracker: fully-actuated}
tracking: {rate: 100}
sim: {duration: 120, dt: 0.01}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.max_speed, below: 0.01}
  - {metric: final.mu_hat_relative_error, below: 0.01}
