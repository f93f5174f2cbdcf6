# Malformed: guidance given twice (YAML would silently keep the second).
# expect: guidance | duplicate key 'guidance' | first on line
# line: 12
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
guidance: {law: motion}
