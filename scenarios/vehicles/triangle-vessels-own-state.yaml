name: triangle-vessels-own-state
description: >-
  triangle-vessels-current (the same current of 5.4 cm/s), but the vessels' trackers do not read
  the simulator's state: each fuses a GNSS-like receiver (10 Hz position fixes, 2 cm noise) with
  its IMU (accelerometer noise 0.02 m/s², a horizontal bias of about 6 cm/s², one tracking period
  of latency; a yaw-rate gyro with noise and a 3 mrad/s bias) in a Kalman filter on planar
  position, velocity and accelerometer bias. The trackers see the estimated position and velocity
  and the gyro's yaw rate (the heading comes from the simulator). The filter learns the biases to
  a few mm/s² in 20 s, its position error stays near a centimetre, and the shape converges as on
  the truth.
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
  mismatch: [0.10, -0.20, 0.15]
guidance: {law: estimator-gain, kappa: 1.0, c1: 0.8, c2: 0.02, rate: 20}
initial:
  positions: {around_shape: {sigma: 0.15}}
  seed: 0
plant:
  vehicle: vessel
  tracker: fully-actuated
  own_state:
    source: estimate
    imu: {accel_noise: 0.02, accel_bias: [0.05, -0.03, 0.0], delay: 0.01, gyro_noise: 0.002,
          gyro_bias: [0.0, 0.0, 0.003]}
    fixes: {rate: 10, noise: 0.02}
world: {current: [0.05, 0.02]}
tracking: {rate: 100}
sim: {duration: 20, dt: 0.01}
expect:
  - {metric: final.max_abs_distance_error, below: 0.01}
  - {metric: tracking.max_gap_to_ideal, below: 0.15}   # as on the truth (0.04-0.12 at seeds 0-3)
  - {metric: own_state.position_rms_error[0], below: 0.02}
  - {metric: own_state.position_rms_error[2], below: 0.02}
  - {metric: own_state.bias_error[0], below: 0.01}
  - {metric: own_state.bias_error[2], below: 0.01}
