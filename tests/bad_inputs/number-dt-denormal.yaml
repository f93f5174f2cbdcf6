# Malformed: a denormal time step (5e-324 s: 2e322 steps for a 0.1 s run).
# expect: sim | more than 2^53
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 5.0e-324}
