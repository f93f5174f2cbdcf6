"""An example plugin package for formation-testbed (see docs/extending.md).

- ``law.saturated_gradient``: the gradient law with each agent's shape term bounded in norm, so
  that the desired accelerations stay within what a vehicle can do;
- ``relative_damping.relative_damping``: the gradient law damped by each agent's velocities
  relative to its neighbours (it declares ``uses_relative_velocity``: the network measures them);
- ``edges.StatelessEdgeLaw``: what the two laws share (each agent's sums at its own end, its errors);
- ``omnibot.OmnibotKind``: a holonomic ground robot (slide joints x, y and a yaw hinge, forces in
  its body frame), with its own MJCF file;
- ``omnibot.OmnibotInversion``: its tracking controller (model inversion, heading hold).

Installed, the four register themselves through entry points; a scenario names them.
"""
