# Malformed: an IMU delay of 3 ms with a 2 ms tracking period.
# expect: plant.own_state.imu.delay | not a whole number of tracking periods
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
    imu: {delay: 0.003}
tracking: {rate: 500}
sim: {duration: 0.1, dt: 0.002}
