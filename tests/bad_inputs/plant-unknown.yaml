# Malformed: a plant that does not exist.
# expect: plant | expected 'ideal', {vehicle} or a list of mappings {vehicle} | (got 'mujoco')
# line: 11
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
plant: mujoco
sim: {duration: 0.1, dt: 0.01}
