# Malformed: c1: yes (YAML reads a boolean, not 1.0).
# expect: guidance.c1 | expected a number, got the boolean true
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance:
  law: gradient
  c1: yes
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
