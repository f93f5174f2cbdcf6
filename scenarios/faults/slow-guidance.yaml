name: slow-guidance
description: >-
  Fault: guidance at 4 Hz on quadrotors whose formation needs about 20 Hz. The zero-order-held
  desired accelerations are a quarter of a second stale and the closed loop loses its phase
  margin: instead of converging, the tetrahedron settles into a large oscillation (speeds above
  1 m/s, shape errors of decimetres, thrust saturating a sixth of the time) and wanders metres
  from its ideal twin, which converges. The same law at 100 Hz converges
  (vehicles/tetra-quadrotor-estimator).
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5, rate: 4}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 20]}}
  seed: 0
plant: {vehicle: quadrotor, tracker: geometric}
tracking: {rate: 500}
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, above: 0.1}
  - {metric: final.max_speed, above: 0.5}
  - {metric: tracking.saturated_fraction[0], above: 0.05}
  - {metric: tracking.max_gap_to_ideal, above: 1.0}
  - {metric: ideal.max_abs_distance_error, below: 0.001}
