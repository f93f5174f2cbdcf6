# Malformed: an alias to an anchor that does not exist.
# expect: invalid YAML | undefined alias 'side'
# line: 7
name: bad
dimension: 2
formation:
  shape: {triangle: {side: *side}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
