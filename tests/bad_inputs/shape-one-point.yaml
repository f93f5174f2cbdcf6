# Malformed: a formation of one agent.
# expect: formation.shape.points | at least 2 agents
# line: 7
name: bad
dimension: 2
formation:
  shape: {points: [[0, 0]]}
  edges: []
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
