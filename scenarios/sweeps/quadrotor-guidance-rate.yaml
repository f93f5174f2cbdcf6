name: quadrotor-guidance-rate
description: >-
  How slowly can the guidance run on quadrotors? Theorem est (estimator-velocity) on a tetrahedron
  of side 2 m of rigid-body quadrotors with the geometric tracker at 500 Hz (sim.dt 0.002 s); the
  guidance rate, a whole number of tracking periods, takes 500, 250, 100, 50, 25 and 10 Hz, each
  from 10 initial conditions (initial.seed 0-9), 20 s each: 60 runs (about 20 s on 2 cores).
  Tabulated: the largest gap between a quadrotor and its ideal double-integrator twin, the RMS
  error between desired and tracked accelerations (per agent, and its max), the shape error, the
  estimates and the share of saturated ticks. Success: the shape within 1 cm at the end (max
  |distance error| below 0.01 m); the gap is not in it, since two initial conditions (seeds 7, 8)
  give gaps above 10 cm at every rate (a saturated start). The base's expectations (written for 60
  s) are cleared. Measured (docs/sweep-guidance-rate.png), medians over the seeds: 500, 250 and
  100 Hz all succeed with gaps of 3.7, 3.8 and 4.1 cm, acceleration RMS errors 0.124-0.129 m/s²
  and shape errors 0.4-0.9 mm; 50 Hz 9 of 10 (4.7 cm, 0.138 m/s², 2.3 mm); 25 Hz is the knee, 3 of
  10 (6.2 cm, 0.179 m/s², 21 mm: settling and the estimates lag); at 10 Hz the sampled loop no
  longer settles and none succeeds (gap 68 cm, 1.58 m/s², shape errors 0.4-1 m, agents still at
  about 1 m/s after 20 s, up to 17 % of ticks saturated).
base: vehicles/tetra-quadrotor-estimator
vary:
  guidance.rate: [500, 250, 100, 50, 25, 10]
  initial.seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
set:
  sim.duration: 20
  expect: []
metrics:
  - tracking.max_gap_to_ideal
  - max(tracking.accel_rms_error)
  - tracking.accel_rms_error
  - final.max_abs_distance_error
  - final.mu_hat_relative_error
  - final.max_speed
  - max(tracking.saturated_fraction)
success:
  - {metric: final.max_abs_distance_error, below: 0.01}
figure:
  x: guidance.rate
  y: null
  metric: [success, tracking.max_gap_to_ideal, max(tracking.accel_rms_error), final.max_abs_distance_error]
  title: "Quadrotors: tracking quality against guidance rate (tracking at 500 Hz, 10 initial conditions each)"
