# Malformed: position fixes at 300 Hz on 2 ms physics steps.
# expect: plant.own_state.fixes.rate | not a whole number of physics steps
# line: 15
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, rate: 100}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
plant:
  vehicle: quadrotor
  own_state:
    source: estimate
    fixes: {rate: 300, noise: 0.01}
tracking: {rate: 500}
sim: {duration: 0.1, dt: 0.002}
