name: tetra-quadrotor-own-state
description: >-
  Theorem est on rigid-body quadrotors whose trackers do not read the simulator's state: each
  fuses its IMU (accelerometer noise 0.05 m/s², a bias of about 0.1 m/s², 4 ms of latency; gyro
  noise and bias) with 50 Hz motion-capture fixes (1 cm noise) in a Kalman filter on position,
  velocity and accelerometer bias, tracking at 250 Hz. The filter learns the biases (to a few
  mm/s² in 10 s), its position error stays at a few millimetres, and the shape converges as on
  the truth.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]   # m²
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5, rate: 125}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
plant:
  vehicle: quadrotor
  tracker: geometric
  own_state:
    source: estimate
    imu: {accel_noise: 0.05, accel_bias: [0.08, -0.05, 0.1], delay: 0.004, gyro_noise: 0.002,
          gyro_bias: [0.002, -0.001, 0.0]}
    fixes: {rate: 50, noise: 0.01}
tracking: {rate: 250}
sim: {duration: 10, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 0.02}
  - {metric: tracking.max_gap_to_ideal, below: 0.1}
  - {metric: own_state.position_rms_error[0], below: 0.008}
  - {metric: own_state.position_rms_error[3], below: 0.008}
  - {metric: own_state.bias_error[0], below: 0.015}
  - {metric: own_state.bias_error[3], below: 0.015}
