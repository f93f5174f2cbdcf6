# Malformed: a null key in a section (reported at its own line).
# expect: sim
# line: 14
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim:
  duration: 0.1
  dt: 0.01
  null: 3
