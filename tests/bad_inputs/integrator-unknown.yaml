# Malformed: an integrator that does not exist.
# expect: sim.integrator | 'rk4', 'semi-implicit' or 'adaptive' | did you mean 'rk4'?
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01, integrator: rk45}
