# Malformed: kapa for kappa.
# expect: guidance.kapa | unknown key 'kapa' | did you mean 'kappa'?
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance:
  law: estimator-gain
  kapa: 1.0
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
