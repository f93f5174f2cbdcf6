name: latency-near-margin
description: >-
  A uniform latency of 0.1 s on every relative-position measurement, about 80% of the delay margin
  of this tetrahedron (side 2 m, c1 = 2, c2 = 0.5, gradient law; the margin measured by
  sweeps/latency-margin is between 0.12 and 0.13 s). Each agent damps with its own, undelayed
  velocity: the formation still converges, but it rings and takes about twice as long as on a
  perfect network; a few hundredths of a second more and it diverges.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
sensing: {latency: 0.1}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 1.0e-4}
  - {metric: final.max_speed, below: 1.0e-4}
  - {metric: network.max_age, near: 0.1, tol: 1.0e-9}
  - {metric: final.time_to_1pct, above: 6.0}
