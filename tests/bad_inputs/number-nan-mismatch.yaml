# Malformed: a NaN mismatch.
# expect: formation.mismatch[2] | finite number | (got nan)
# line: 8
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
  mismatch: [0, 0, .nan]
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
