# Malformed: an override for agent 7 of 4.
# expect: sensing.agents.7 | there is no agent 7 | 1 to 4
# line: 14
name: bad
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: gradient, c1: 2.0, c2: 0.5}
initial:
  positions: {around_shape: {sigma: 0.2}}
sim: {duration: 0.1, dt: 0.002}
sensing:
  agents:
    7: {latency: 0.1}
