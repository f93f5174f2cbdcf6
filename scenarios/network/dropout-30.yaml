name: dropout-30
description: >-
  Theorem est with 30% of the measurements lost: every agent holds the last relative position it
  received (its age known) until a new one arrives. At 500 measurements a second a held value is
  a few milliseconds old, and the estimators still learn the mismatches: the shape converges and
  the formation stops as on a perfect network. The summary's network block counts the
  measurements delivered (70%) and their mean age.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5}
sensing: {dropout: 0.3}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: network.delivered_fraction, near: 0.7, tol: 0.01}
  - {metric: network.mean_age, near: 0.00086, tol: 0.0001}
  - {metric: final.max_abs_distance_error, below: 0.001}
  - {metric: final.mu_hat_relative_error, below: 0.01}
  - {metric: final.max_speed, below: 0.001}
