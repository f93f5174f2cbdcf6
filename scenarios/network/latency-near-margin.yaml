name: latency-near-margin
description: >-
  A uniform latency of 0.1 s on every relative-position measurement, about 80% of the delay margin
  of this tetrahedron (side 2 m, c1 = 2, c2 = 0.5, gradient law; sweeps/latency-margin measures
  the margin at about 0.12 s). Each agent damps with its own, undelayed velocity: the formation
  still converges, but it rings and takes about 12 s to reach 1% against 4 s on a perfect
  network; a few hundredths of a second more and it no longer settles.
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
