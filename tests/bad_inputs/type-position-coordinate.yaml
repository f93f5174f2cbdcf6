# Malformed: a coordinate that is not a number.
# expect: initial.positions[1][1] | valid number | (got 'x')
# line: 12
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions:
    - [0, 0]
    - [1, x]
    - [0, 1]
sim: {duration: 0.1, dt: 0.01}
