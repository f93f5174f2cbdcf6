name: order-second
description: >-
  Second-order guidance (Theorem rec) on rigid-body quadrotors: a tetrahedron of side 2 m climbing
  at 0.3 m/s while its base spins at 0.6 rad/s. The desired accelerations include the centripetal
  ones the motion needs, so the geometric controller follows them and the shape holds. Compare
  order-first, the same motion from first-order guidance through a velocity loop.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance:
  law: motion
  c1: 2.0
  c2: 0.5
  rate: 100
  motion: {velocity: [0, 0, 0.3], angular_velocity: [0, 0, 0.6]}
initial:
  positions: {around_shape: {sigma: 0.1, offset: [0, 0, 2]}}
  seed: 0
plant: {vehicle: quadrotor, tracker: geometric}
tracking: {rate: 500}
sim: {duration: 30, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: final.speeds[3], near: 0.3, tol: 0.006}
  - {metric: tracking.accel_rms_error[0], below: 0.2}
  - {metric: ideal.max_abs_distance_error, below: 1.0e-6}
