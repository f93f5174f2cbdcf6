name: range-bias-estimator
description: >-
  The range bias of range-bias with Theorem est's estimators: the tails estimate the disagreement
  the bias causes and cancel it, so the formation stops. The estimator compensates the bias the
  way it compensates a mismatch (the distances it settles to are those agent 2 believes).
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5, rate: 100}
sensors: {range_bias: [0.0, 0.02, 0.0, 0.0]}
initial:
  positions: {around_shape: {sigma: 0.1, offset: [0, 0, 5]}}
  seed: 0
plant: {vehicle: point-mass, tracker: indi}
tracking: {rate: 500}
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: final.max_speed, below: 0.005}
  - {metric: final.centroid_speed, below: 0.001}
