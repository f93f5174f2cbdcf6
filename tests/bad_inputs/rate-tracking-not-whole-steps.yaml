# Malformed: a tracking period of 1/333 s on 2 ms physics steps.
# expect: tracking.rate | not a whole number of physics steps
# line: 12
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, rate: 100}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
plant: {vehicle: point-mass, tracker: inversion}
tracking: {rate: 333}
sim: {duration: 0.1, dt: 0.002}
