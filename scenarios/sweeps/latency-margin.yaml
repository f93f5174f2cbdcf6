name: latency-margin
description: >-
  The delay margin measured: the largest uniform latency on every relative-position measurement
  for which the gradient law still brings the tetrahedron of network/latency-near-margin (side
  2 m, c1 = 2, c2 = 0.5) to rest, on the ideal plant (double integrators, inputs held between
  0.002 s ticks) and on rigid-body quadrotors (geometric tracking and guidance at 500 Hz, the same
  0.002 s tick). Each agent's own velocity is undelayed. Latencies 0.08-0.16 s, two initial
  conditions each, 60 s per run. Stable: every speed below 1 mm/s at the end (an unstable run
  rings up or diverges). Measured (44 runs, about 6 minutes on 2 cores): the ideal plant comes to
  rest from both initial conditions up to 0.115 s, from one of two at 0.12 s (the decay is very
  slow there) and from neither at 0.125 s or more; quadrotors up to 0.105 s and from neither at
  0.11 s or more (the tracking lag takes about 10 ms off the margin).
base: ../network/latency-near-margin.yaml
vary:
  plant: [ideal, {vehicle: quadrotor, tracker: geometric}]
  sensing.latency: [0.08, 0.09, 0.1, 0.105, 0.11, 0.115, 0.12, 0.125, 0.13, 0.14, 0.16]
  initial.seed: [0, 1]
set:
  tracking.rate: 500
  expect: []
metrics:
  - final.max_speed
  - final.max_abs_distance_error
  - network.max_age
success:
  - {metric: final.max_speed, below: 1.0e-3}
figure:
  x: sensing.latency
  y: plant
  metric: [success, final.max_speed]
  title: "Delay margin: success (at rest after 60 s) against a uniform latency, ideal plant and quadrotors"
