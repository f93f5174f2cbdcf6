name: relative-damping-latency
description: >-
  A plugin law that needs its neighbours' velocities: the gradient law damped only by each agent's
  velocity relative to its neighbours (velocity consensus), on a tetrahedron under a 30 ms latency
  and 20% dropout. The relative velocities travel with the relative positions (as old, lost
  together). The shape converges to 1 mm; the damping never acts on the common velocity, so the
  formation keeps the little it picks up while the two ends of an edge disagree.
dimension: 3
formation:
  shape: {tetrahedron: {side: 2.0}}
guidance: {law: relative-damping, c1: 1.0, c2: 0.5}
sensing: {latency: 0.03, dropout: 0.2}
initial:
  positions: {around_shape: {sigma: 0.2, offset: [0, 0, 2]}}
  seed: 0
sim: {duration: 40, dt: 0.002}
expect:
  - {metric: final.max_abs_distance_error, below: 1.0e-3}
  - {metric: network.delivered_fraction, near: 0.8, tol: 0.01}
