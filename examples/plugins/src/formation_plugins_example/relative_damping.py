"""A gradient law damped by relative velocities: u_i = -c1 Σ_{j∈N_i} (v_i - v_j) - c2 Σ_k b_ik z_k e_k^(i).

The damping acts only on the agents' velocities relative to their neighbours (as in velocity
consensus), never on the formation's common velocity: summed over the agents both terms vanish
(each edge enters its two ends with opposite signs), so without mismatches the centroid moves at
its initial mean velocity for ever. With V = ½||v||² + c2/4 ||e||², dV/dt = -c1 Σ_k ||ż_k||² ≤ 0.

Each agent needs its neighbours' relative velocities: the law declares ``uses_relative_velocity``
and the network then measures them with each relative position (the same latency, dropout and
heading, their own noise ``sensing.relative_velocity_noise``; see docs/sensing.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from formation_plugins_example.edges import StatelessEdgeLaw
from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Formation
from guidance.views import View
from testbed import InputError, LawContext, LawParams


@dataclass(frozen=True, eq=False)
class RelativeDampingLaw(StatelessEdgeLaw):
    """The law: p, v (n, m) -> desired accelerations (n, m); no state of its own."""

    name: str = "relative-damping"
    order: int = 2
    has_estimator: bool = False
    has_motion: bool = False
    uses_relative_velocity: bool = True  # rates_view reads view.zdot_tail and view.zdot_head

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        f = self.formation
        z = relative_positions(p, f.graph)
        zdot = relative_positions(v, f.graph)  # ż = Bᵀ v, the same product as z
        e = squared_errors(z, f.d2_head)
        return self._output(z, z, zdot, zdot, e + f.mismatch, e), s[:0]

    def rates_view(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The same law from each agent's own measurements: each end's error from the z it
        measured and the ż measured with it (both zero on an edge lost to it)."""
        if view.zdot_tail is None or view.zdot_head is None:
            raise ValueError("relative-damping needs the relative velocities in its view")
        e_t, e_h = self.own_errors(view)
        return self._output(view.z_tail, view.z_head, view.zdot_tail, view.zdot_head, e_t, e_h), s[:0]

    def _output(self, zt: FloatArray, zh: FloatArray, zdot_t: FloatArray, zdot_h: FloatArray, e_t: FloatArray,
                e_h: FloatArray) -> FloatArray:
        """-c1 Σ_k b_ik ż_k - c2 Σ_k b_ik z_k e_k^(i), each agent from its own end's rows (n, m)."""
        damping = self.at_ends(zdot_t, zdot_h)  # Σ_j (v_i - v_j): +ż at the tail, -ż at the head
        shape = self.at_ends(zt * e_t[:, None], zh * e_h[:, None])
        out: FloatArray = -self.c1 * damping - self.c2 * shape
        return out

    def lyapunov(self, p: FloatArray, v: FloatArray, s: FloatArray) -> float:
        return float(self.lyapunov_samples(p[None], v[None], s[None])[0])

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """V = ½||v||² + c2/4 ||e||² per sample (K,); NaN with mismatches (no equilibrium at rest)."""
        f = self.formation
        if np.any(f.mismatch != 0):
            return np.full(p.shape[0], np.nan)
        e = squared_errors(relative_positions(p, f.graph), f.d2_head)
        out: FloatArray = 0.5 * np.einsum("kij,kij->k", v, v) + 0.25 * self.c2 * np.einsum("ki,ki->k", e, e)
        return out


class RelativeDamping:
    """The registry's factory (its attributes describe the law; c1 and c2 are LawParams')."""

    params = LawParams
    order = 2
    has_estimator = False
    has_motion = False
    description = "the gradient law damped by each agent's velocities relative to its neighbours"

    def __call__(self, formation: Formation, params: Any, context: LawContext) -> RelativeDampingLaw:
        if context.range_bias is not None:
            raise InputError("relative-damping does not model a range bias", field="sensors.range_bias")
        return RelativeDampingLaw(formation, c1=params.c1, c2=params.c2)


relative_damping = RelativeDamping()
