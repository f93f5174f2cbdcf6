# Malformed: velocities: zeros (the word is zero).
# expect: initial.velocities | expected 'zero', a list of [ x, y(, z) ] rows, {random: {max_speed}} or {normal: {sigma}} | did you mean 'zero'?
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
  velocities: zeros
sim: {duration: 0.1, dt: 0.01}
