"""What the example laws share: a stateless law on a formation, the sums over each agent's edges
at its own end, and each end's own errors from what it measured."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from guidance.graph import FloatArray
from guidance.laws import Formation
from guidance.views import View


@dataclass(frozen=True, eq=False)
class StatelessEdgeLaw:
    """A law without a state of its own (``s`` is empty) on ``formation``, with gains c1, c2."""

    formation: Formation
    c1: float = 1.0
    c2: float = 1.0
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

    def at_ends(self, at_tail: FloatArray, at_head: FloatArray) -> FloatArray:
        """Σ_k over each agent's edges (n, m) of the rows (E, m) measured at its own end."""
        out: FloatArray = self._S1 @ at_tail + self._S2 @ at_head
        return out

    def own_errors(self, view: View) -> tuple[FloatArray, FloatArray]:
        """Each end's own error (E,): the tail's ||z||² - (d² - mu), the head's ||z||² - d², zero
        on an edge lost to it."""
        f = self.formation
        zt, zh = view.z_tail, view.z_head
        e_t = (np.einsum("ij,ij->i", zt, zt) - f.d2_head + f.mismatch) * view.seen_tail
        e_h = (np.einsum("ij,ij->i", zh, zh) - f.d2_head) * view.seen_head
        return e_t, e_h
