# Malformed: GNSS-like fixes at 30 Hz on a vessel's 10 ms physics steps.
# expect: plant.own_state.fixes.rate | not a whole number of physics steps
# line: 16
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
guidance: {law: gradient, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.2}}
plant:
  vehicle: vessel
  tracker: fully-actuated
  own_state:
    source: estimate
    fixes: {rate: 30, noise: 0.02}
tracking: {rate: 50}
sim: {duration: 0.1, dt: 0.01}
