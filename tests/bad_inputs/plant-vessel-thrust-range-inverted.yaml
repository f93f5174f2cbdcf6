# Malformed: a vessel whose stern propellers have their thrust range inverted (min > max).
# expect: plant.params | stern_thrust | min < max
# line: 12
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 2.0}}
guidance: {law: gradient, c1: 1.0, c2: 0.3, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.1}}
tracking: {rate: 100}
plant: {vehicle: vessel, tracker: fully-actuated, params: {stern_thrust: [3.0, -2.0]}}
sim: {duration: 0.1, dt: 0.01}
