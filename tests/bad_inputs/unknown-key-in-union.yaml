# Malformed: uniformm for uniform in initial.positions.
# expect: initial.positions.uniformm | did you mean 'uniform'? | expected a list of [ x, y(, z) ] rows, {uniform: {low, high}} or {around_shape: {sigma}}
# line: 10
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {uniformm: {low: 0, high: 5}}
sim: {duration: 0.1, dt: 0.01}
