# Malformed: an infinite duration.
# expect: sim.duration | finite number | (got inf)
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: .inf, dt: 0.01}
