# Malformed: a guidance block without its law.
# expect: guidance.law | required field is missing | 'gradient', 'estimator-velocity'
# line: 8
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {c1: 1.0}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
