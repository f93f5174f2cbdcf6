# Malformed: an integer key in a section (reported at its own line, not at the section's).
# expect: sim | 3
# line: 13
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim:
  duration: 0.1
  3: 0.01
