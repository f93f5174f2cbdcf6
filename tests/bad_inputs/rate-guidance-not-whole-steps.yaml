# Malformed: a guidance period of 1/300 s on 2 ms physics steps.
# expect: guidance.rate | not a whole number of physics steps
# line: 8
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, rate: 300}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
plant: {vehicle: point-mass, tracker: inversion}
tracking: {rate: 500}
sim: {duration: 0.1, dt: 0.002}
