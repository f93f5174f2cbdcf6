# Malformed: a name with a space (it names the output directory).
# expect: name | may hold only letters, digits | (got 'my run')
# line: 4
name: my run
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
