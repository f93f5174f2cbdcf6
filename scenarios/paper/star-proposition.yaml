name: star-proposition
description: >-
  The star topology of the Proposition: the acyclic triangle of eq. (Bt) (agent 2 estimates edges
  2-1 and 2-3, agent 3 edge 3-1), plus agents 4, 5 and 6 each linked to agents 2 and 3, which
  estimate. With Theorem est every error but e_2 (edge 2-3) vanishes, and |e_2| stays within the
  bound of Theorem est for all time.
dimension: 2
formation:
  shape:
    points: [[0, 0], [10, 0], [5, 8.660254], [15, 8.660254], [10, 17.320508], [20, 17.320508]]
  edges: [[2, 1], [2, 3], [3, 1], [2, 4], [3, 4], [2, 5], [3, 5], [2, 6], [3, 6]]
  mismatch: [1.5, -2.0, 1.0, 0.8, -1.2, 0.5, 1.4, -0.6, 0.9]
guidance:
  law: estimator-velocity
initial:
  positions: {around_shape: {sigma: 0.5}}
  velocities: {normal: {sigma: 0.2}}
  seed: 0
sim: {duration: 200.0, dt: 0.001}
expect:
  - {metric: final.squared_errors[0], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[2], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[3], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[4], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[5], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[6], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[7], near: 0, tol: 1.0e-5}
  - {metric: final.squared_errors[8], near: 0, tol: 1.0e-5}
  - {metric: final.max_speed, below: 1.0e-5}
  - {metric: final.within_estimator_bound, equals: true}
