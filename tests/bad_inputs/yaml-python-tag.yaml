# Malformed: a Python object tag.
# expect: invalid YAML | plain data only
# line: 4
name: !!python/object:os.system bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
