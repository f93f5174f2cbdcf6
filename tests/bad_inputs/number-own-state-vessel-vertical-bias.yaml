# Malformed: a vertical accelerometer bias on a surface vessel (its filter runs on x and y only).
# expect: plant.own_state.imu.accel_bias | no vertical motion | set it to 0
# line: 16
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
guidance: {law: gradient, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.2}}
plant:
  vehicle: vessel-underactuated
  own_state:
    source: estimate
    imu:
      accel_bias: [0.05, -0.03, 0.1]
tracking: {rate: 50}
sim: {duration: 0.1, dt: 0.01}
