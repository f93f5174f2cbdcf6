# Malformed: a negative accelerometer noise.
# expect: plant.own_state.imu.accel_noise | greater than or equal to 0
# line: 15
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, rate: 100}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
plant:
  vehicle: quadrotor
  own_state:
    source: estimate
    imu: {accel_noise: -0.1}
tracking: {rate: 500}
sim: {duration: 0.1, dt: 0.002}
