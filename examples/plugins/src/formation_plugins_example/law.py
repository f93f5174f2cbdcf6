"""A saturated gradient law: u_i = -c1 v_i - sat(c2 Σ_k b_ik z_k e_k^(i), max_accel).

Written only against the public API of :mod:`guidance` (graph products and squared errors), as a
third-party law would be. Each agent bounds its own shape term, so the law stays distributed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import Field

from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Formation
from guidance.views import View
from testbed import InputError, LawContext, LawParams
from testbed.fields import PositiveFloat


class SaturatedGradientParams(LawParams):
    """The ``guidance`` block of the law (``law``, ``c1``, ``c2``, ``rate`` are inherited)."""

    max_accel: PositiveFloat = Field(2.0, description="bound on each agent's shape term [m/s^2]")


@dataclass(frozen=True, eq=False)
class SaturatedGradientLaw:
    """The law: p, v (n, m) -> desired accelerations (n, m); no state of its own."""

    formation: Formation
    c1: float = 1.0
    c2: float = 1.0
    max_accel: float = 2.0
    name: str = "saturated-gradient"
    order: int = 2
    has_estimator: bool = False
    has_motion: bool = False
    _S1: FloatArray = field(init=False, repr=False)
    _S2: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        g = self.formation.graph
        object.__setattr__(self, "_S1", g.S1)
        object.__setattr__(self, "_S2", g.S2)

    @property
    def state_size(self) -> int:
        return 0

    def initial_state(self) -> FloatArray:
        return np.zeros(0)

    def mu_hat(self, s: FloatArray) -> FloatArray | None:
        return None

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        f = self.formation
        z = relative_positions(p, f.graph)
        e = squared_errors(z, f.d2_head)
        # the tail prescribes d² - mu, so its own error is e + mu; the head's is e
        shape = self.c2 * (self._S1 @ (z * (e + f.mismatch)[:, None]) + self._S2 @ (z * e[:, None]))
        return -self.c1 * v - self._saturate(shape), s[:0]

    def rates_view(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The same law from each agent's own measurements (an imperfect network, docs/sensing.md):
        each end's error from the z it measured, zero on an edge lost to it."""
        f = self.formation
        zt, zh = view.z_tail, view.z_head
        e_t = (np.einsum("ij,ij->i", zt, zt) - f.d2_head + f.mismatch) * view.seen_tail
        e_h = (np.einsum("ij,ij->i", zh, zh) - f.d2_head) * view.seen_head
        shape = self.c2 * (self._S1 @ (zt * e_t[:, None]) + self._S2 @ (zh * e_h[:, None]))
        return -self.c1 * view.v - self._saturate(shape), s[:0]

    def _saturate(self, shape: FloatArray) -> FloatArray:
        norm = np.linalg.norm(shape, axis=1, keepdims=True)
        out: FloatArray = shape * np.minimum(1.0, self.max_accel / np.maximum(norm, 1e-300))
        return out

    def lyapunov(self, p: FloatArray, v: FloatArray, s: FloatArray) -> float:
        return float("nan")

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        return np.full(p.shape[0], np.nan)  # the saturation breaks the gradient's energy identity


class SaturatedGradient:
    """The registry's factory: what the entry point names (its attributes describe the law)."""

    params = SaturatedGradientParams
    order = 2
    has_estimator = False
    has_motion = False
    description = "the gradient law with each agent's shape term bounded by max_accel"

    def __call__(self, formation: Formation, params: Any, context: LawContext) -> SaturatedGradientLaw:
        if context.range_bias is not None:
            raise InputError("saturated-gradient does not model a range bias", field="sensors.range_bias")
        return SaturatedGradientLaw(formation, c1=params.c1, c2=params.c2, max_accel=params.max_accel)


saturated_gradient = SaturatedGradient()
