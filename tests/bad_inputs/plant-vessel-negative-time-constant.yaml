# Malformed: a vessel whose thrusters have a negative time constant.
# expect: plant.params.time_constant | greater than 0
# line: 13
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 2.0}}
guidance: {law: gradient, c1: 1.0, c2: 0.3, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.1}}
tracking: {rate: 100}
plant: {vehicle: vessel-underactuated, tracker: underactuated,
        params: {time_constant: -0.1}}
sim: {duration: 0.1, dt: 0.01}
