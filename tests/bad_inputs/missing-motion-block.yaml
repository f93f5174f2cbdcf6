# Malformed: law motion without a motion block.
# expect: guidance.motion | law motion needs a motion block
name: bad
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: motion}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
