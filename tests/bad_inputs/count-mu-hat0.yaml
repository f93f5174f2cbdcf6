# Malformed: initial estimates for two edges of three.
# expect: guidance.mu_hat0 | needs one value per edge (3), got 2
# line: 8
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: estimator-velocity, mu_hat0: [0, 0]}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
