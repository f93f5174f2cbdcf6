# Malformed: a current with three components (the water current is planar, world x and y).
# expect: world.current | at most 2 items
# line: 13
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 2.0}}
guidance: {law: gradient, c1: 1.0, c2: 0.3, rate: 50}
initial:
  positions: {around_shape: {sigma: 0.1}}
tracking: {rate: 100}
plant: {vehicle: vessel, tracker: fully-actuated}
world: {current: [0.1, 0.0, 0.0]}
sim: {duration: 0.1, dt: 0.01}
