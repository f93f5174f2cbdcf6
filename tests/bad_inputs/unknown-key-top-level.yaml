# Malformed: dimenson for dimension.
# expect: dimenson | did you mean 'dimension'?
# line: 5
name: bad
dimenson: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
