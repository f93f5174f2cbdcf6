name: range-bias
description: >-
  Fault: agent 2's range sensor reads every distance 2 cm long (a range bias, a physical cause of
  mismatches). Under the plain gradient law its neighbours and it disagree on every shared
  distance: the tetrahedron is distorted and drifts for ever at a steady speed, as Section III
  predicts for mismatches. Compare range-bias-estimator.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5, rate: 100}
sensors: {range_bias: [0.0, 0.02, 0.0, 0.0]}
initial:
  positions: {around_shape: {sigma: 0.1, offset: [0, 0, 5]}}
  seed: 0
plant: {vehicle: point-mass, tracker: indi}
tracking: {rate: 500}
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: final.centroid_speed, above: 0.005}              # it keeps moving ...
  - {metric: final.steady.speed_change, below: 1.0e-3}        # ... at a steady speed
  - {metric: final.max_abs_distance_error, above: 0.005}      # with a distorted shape
