# Malformed: initial positions given as the bare word uniform.
# expect: initial.positions | did you mean {uniform: {low, high}}?
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: uniform
sim: {duration: 0.1, dt: 0.01}
