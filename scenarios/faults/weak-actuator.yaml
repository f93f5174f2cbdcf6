name: weak-actuator
description: >-
  Fault: agent 4 of a point-mass tetrahedron has a fifteenth of the horizontal authority of the others
  (max_tilt 2 degrees instead of 30). Its thrust saturates hard while the formation forms, so it
  lags its ideal twin and the others wait for it; once the demands fall inside its limits the
  shape still converges (Theorem est removes the mismatches) - only later.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
  mismatch: [0.05, -0.10, 0.08, -0.05, 0.02, 0.06]
guidance: {law: estimator-velocity, c1: 2.0, c2: 0.5, rate: 100}
initial:
  positions: {around_shape: {sigma: 0.25, offset: [0, 0, 2]}}
  seed: 1
plant:
  - {vehicle: point-mass, tracker: inversion, agents: [1, 2, 3]}
  - {vehicle: point-mass, tracker: inversion, agents: [4], params: {max_tilt: 0.035}}
tracking: {rate: 500}
sim: {duration: 60, dt: 0.002}
expect:
  - {metric: tracking.saturated_fraction[3], above: 0.005}    # agent 4 saturates ...
  - {metric: tracking.saturated_fraction[0], below: 0.001}    # ... the others do not
  - {metric: tracking.max_gap_to_ideal, above: 0.05}          # it falls behind its twin
  - {metric: final.max_abs_distance_error, below: 0.01}       # and the shape still converges
