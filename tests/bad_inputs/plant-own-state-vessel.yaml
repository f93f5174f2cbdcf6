# Malformed: an estimated own state on surface vessels (flying vehicles only).
# expect: plant.own_state.source | for flying vehicles
# line: 14
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 4.0}}
guidance: {law: gradient, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.2}}
plant:
  vehicle: vessel
  own_state:
    source: estimate
tracking: {rate: 50}
sim: {duration: 0.1, dt: 0.01}
