name: tetra-quadrotor-estimator
description: >-
  Theorem est on vehicles: a tetrahedron of side 2 m of rigid-body quadrotors (four rotors with
  lag, attitude dynamics) with mismatched distances. The guidance (100 Hz) outputs desired
  accelerations; the geometric controller (thrust vector, attitude, mixer) tracks them at 500 Hz.
  The estimates converge to the mismatches, the shape to the tetrahedron and the formation stops.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]   # m², about 1-2.5 cm of disagreement per edge
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5, rate: 100}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
plant: {vehicle: quadrotor, tracker: geometric}
tracking: {rate: 500}
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.max_speed, below: 0.01}
  - {metric: final.mu_hat_relative_error, below: 0.01}
  - {metric: tracking.max_gap_to_ideal, below: 0.1}
