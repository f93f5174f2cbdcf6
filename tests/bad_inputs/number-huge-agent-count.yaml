# Malformed: a random framework of 100000 agents.
# expect: formation.shape.random.agents | at most 1000 agents are supported, got 100000
# line: 7
name: bad
dimension: 2
formation:
  shape: {random: {agents: 100000}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
