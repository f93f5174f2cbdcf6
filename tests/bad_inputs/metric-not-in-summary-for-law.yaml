# Malformed: assumption1 for a law that does not check it.
# expect: expect[0].metric | analysis.assumption1 is null for law gradient | estimator-gain
# line: 12
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
expect:
  - {metric: analysis.assumption1.hurwitz, equals: true}
sim: {duration: 0.1, dt: 0.01}
