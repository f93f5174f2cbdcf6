"""A saturated gradient law: u_i = -c1 v_i - sat(c2 Σ_k b_ik z_k e_k^(i), max_accel).

Written only against the public API of :mod:`guidance` (graph products and squared errors), as a
third-party law would be. Each agent bounds its own shape term, so the law stays distributed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import Field

from formation_plugins_example.edges import StatelessEdgeLaw
from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Formation
from guidance.views import View
from testbed import InputError, LawContext, LawParams
from testbed.fields import PositiveFloat


class SaturatedGradientParams(LawParams):
    """The ``guidance`` block of the law (``law``, ``c1``, ``c2``, ``rate`` are inherited)."""

    max_accel: PositiveFloat = Field(2.0, description="bound on each agent's shape term [m/s^2]")


@dataclass(frozen=True, eq=False)
class SaturatedGradientLaw(StatelessEdgeLaw):
    """The law: p, v (n, m) -> desired accelerations (n, m); no state of its own."""

    max_accel: float = 2.0
    name: str = "saturated-gradient"
    order: int = 2
    has_estimator: bool = False
    has_motion: bool = False

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        f = self.formation
        z = relative_positions(p, f.graph)
        e = squared_errors(z, f.d2_head)
        # the tail prescribes d² - mu, so its own error is e + mu; the head's is e
        shape = self.c2 * self.at_ends(z * (e + f.mismatch)[:, None], z * e[:, None])
        return -self.c1 * v - self._saturate(shape), s[:0]

    def rates_view(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The same law from each agent's own measurements (an imperfect network, docs/sensing.md):
        each end's error from the z it measured, zero on an edge lost to it."""
        e_t, e_h = self.own_errors(view)
        shape = self.c2 * self.at_ends(view.z_tail * e_t[:, None], view.z_head * e_h[:, None])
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
