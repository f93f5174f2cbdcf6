# Hostile: an alias inside the node it names (a cycle; a naive walker loops for ever).
# expect: the alias *r refers to a node that contains it | cycle
# line: 5
name: bad
description: &r [*r]
dimension: 2
formation:
  shape: {triangle: {side: 1.0}}
guidance: {law: gradient}
initial:
  positions: {around_shape: {sigma: 0.1}}
sim: {duration: 0.1, dt: 0.01}
