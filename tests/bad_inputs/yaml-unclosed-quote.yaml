# Malformed: a quoted string that is never closed.
# expect: invalid YAML | quoted scalar started on line
name: "bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
