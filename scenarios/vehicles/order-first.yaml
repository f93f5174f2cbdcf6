name: order-first
description: >-
  First-order guidance of the same motion as order-second: the single-integrator motion law
  outputs desired velocities, and a velocity loop (a = 2 (v_des - v) plus the desired velocity's
  rate over the last guidance period as feed-forward) turns them into the accelerations the
  geometric controller tracks. With the feed-forward the shape converges as well as under
  order-second (without it, tracking.velocity_feedforward=false, the loop lags the rotating
  velocity field and the shape stays 3 cm off); what remains is the loop's lag on the motion: the
  fleet runs about 0.5 m off its ideal twin, four times order-second's gap.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance:
  law: first-order-motion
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
  - {metric: final.max_abs_distance_error, below: 0.01}   # as order-second, thanks to the feed-forward
  - {metric: tracking.max_gap_to_ideal, above: 0.3}        # order-second: 0.12
  - {metric: ideal.max_abs_distance_error, below: 1.0e-6} # the law itself is fine on single integrators
