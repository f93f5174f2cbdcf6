"""The ideal plant under an imperfect network: exact double (or single) integrators whose inputs
each agent holds between its own guidance ticks.

Every base tick (``k`` integrator steps of ``dt``) the network samples the true state; the agents
whose clock fires evaluate the law from their own view and hold the result. Between ticks the
integration is exact for a held input: p += v t + u t²/2, v += u t (first order: p += u t, v = u).
An estimator state advances by forward Euler at the base tick with the rates its tails last
computed, as on board.
"""

from __future__ import annotations

import numpy as np

from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Law, PerAgentLaw
from testbed.metrics.trace import ErrorTrace
from testbed.plants.ideal.kernels import ErrorObserver, RatesFn, ViewRates
from testbed.plants.ideal.sampled_kernel import sampled_steps_kernel
from testbed.sensing.network import Network


class SampledIdealPlant:
    """Ideal agents, each acting on its own view at its own clock (see the module docstring)."""

    def __init__(self, law: PerAgentLaw, p0: FloatArray, v0: FloatArray, dt: float, network: Network, k: int = 1):
        self.law: Law = law
        self.dt, self.k = dt, k
        self.network = network
        self.view_rates = ViewRates.of(law)
        self.law_rates: RatesFn = self.view_rates.truth
        self.p = np.array(p0, dtype=np.float64)
        self.v = np.array(v0, dtype=np.float64)
        self.s = law.initial_state().astype(np.float64)
        self.u = np.zeros_like(self.p)
        self.ds = np.zeros_like(self.s)
        g = law.formation.graph
        self._tails = np.asarray(g.tails)
        self.trace = ErrorTrace(squared_errors(relative_positions(self.p, g), law.formation.d2_head))
        self._observe = ErrorObserver(law, self.trace.buf)
        self._observe(self.p, 0)
        self.steps = 0
        kernel = self.view_rates.kernel
        self._law_args = None if kernel is None or not network.compiled else kernel.args
        E, (n, m) = g.num_edges, self.p.shape
        self._scratch = (np.zeros((E, m)), np.zeros((E, m)), np.zeros((n, m)), np.zeros_like(self.s))
        self._tick(0)
        if law.order == 1:
            self.v[...] = self.u

    def _tick(self, j: int) -> None:
        net = self.network
        view = net.tick(j, self.p, self.v)
        fired = net.fired
        if not fired.any():
            return
        u, ds = self.view_rates(view, self.s)
        self.u[fired] = u[fired]
        if ds.shape[0]:
            own = fired[self._tails]  # each estimate is its edge's tail's
            self.ds[own] = ds[own]

    def advance_to(self, step: int) -> None:
        dt, k = self.dt, self.k
        if self._law_args is not None and step > self.steps:
            # the whole stretch in one compiled call, the network ticking inside it
            sampled_steps_kernel(self.p, self.v, self.s, self.u, self.ds, dt, step - self.steps, self.steps, k,
                                 self.trace.buf, self.network.state_args(), self._law_args, *self._scratch)
            self.network.sync()
            self.steps = step
            return
        order2 = self.law.order == 2
        while self.steps < step:
            j0 = self.steps // k
            nxt = min(step, (j0 + 1) * k)
            for i in range(self.steps, nxt):  # one vectorised update per integrator step
                if order2:
                    self.p += dt * self.v + (0.5 * dt * dt) * self.u
                    self.v += dt * self.u
                else:
                    self.v[...] = self.u
                    self.p += dt * self.u
                self.s += dt * self.ds
                self._observe(self.p, i + 1)
            self.steps = nxt
            if self.steps % k == 0:
                self._tick(self.steps // k)
                if not order2:
                    self.v[...] = self.u

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.p, self.v, self.s

    def extras(self) -> dict[str, FloatArray]:
        return {"command": self.u, **self.network.recorded(self.p)}

    def fault(self) -> str | None:
        return None

    def summary(self) -> dict[str, object]:
        return {"integrator": "exact-hold", "backend": self.view_rates.backend, "solver_steps": self.steps,
                "network": self.network.summary()}
