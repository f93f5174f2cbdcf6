# Malformed: a uniform range with high below low.
# expect: initial.positions.uniform | high (0.0) must be greater than low (5.0)
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 5, high: 0}}
sim: {duration: 0.1, dt: 0.01}
