"""Integrators for the ideal plant: double integrators p' = v, v' = u(p, v, s), s' = ds(p, v, s).

For a first-order law (desired velocities) the ideal plant is a single integrator, p' = u.
Fixed-step RK4 and semi-implicit Euler advance in place; the adaptive DOP853 integrator wraps
scipy's stepper and is sampled through its dense output.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.integrate import DOP853

from guidance.graph import FloatArray
from guidance.laws import Law

IntegratorName = Literal["rk4", "semi-implicit", "adaptive"]


def rk4_steps(law: Law, p: FloatArray, v: FloatArray, s: FloatArray, dt: float, nsteps: int) -> None:
    """Advance (p, v, s) in place by ``nsteps`` classical RK4 steps of ``dt``."""
    rates = law.rates
    h2, h6 = 0.5 * dt, dt / 6.0
    if law.order == 1:
        for _ in range(nsteps):
            u1, r1 = rates(p, v, s)
            u2, r2 = rates(p + h2 * u1, v, s + h2 * r1)
            u3, r3 = rates(p + h2 * u2, v, s + h2 * r2)
            u4, r4 = rates(p + dt * u3, v, s + dt * r3)
            p += h6 * (u1 + 2.0 * (u2 + u3) + u4)
            s += h6 * (r1 + 2.0 * (r2 + r3) + r4)
            v[...] = rates(p, v, s)[0]
        return
    for _ in range(nsteps):
        a1, r1 = rates(p, v, s)
        v2 = v + h2 * a1
        a2, r2 = rates(p + h2 * v, v2, s + h2 * r1)
        v3 = v + h2 * a2
        a3, r3 = rates(p + h2 * v2, v3, s + h2 * r2)
        v4 = v + dt * a3
        a4, r4 = rates(p + dt * v3, v4, s + dt * r3)
        p += h6 * (v + 2.0 * (v2 + v3) + v4)
        v += h6 * (a1 + 2.0 * (a2 + a3) + a4)
        s += h6 * (r1 + 2.0 * (r2 + r3) + r4)


def semi_implicit_steps(law: Law, p: FloatArray, v: FloatArray, s: FloatArray, dt: float, nsteps: int) -> None:
    """Symplectic (semi-implicit) Euler: v and s first from the current state, then p with the new v."""
    rates = law.rates
    if law.order == 1:
        for _ in range(nsteps):
            u, r = rates(p, v, s)
            v[...] = u
            s += dt * r
            p += dt * u
        return
    for _ in range(nsteps):
        a, r = rates(p, v, s)
        v += dt * a
        s += dt * r
        p += dt * v


class AdaptiveIntegrator:
    """DOP853 with tolerances ``rtol``/``atol``; ``advance_to(t)`` leaves the state at exactly t."""

    def __init__(self, law: Law, p: FloatArray, v: FloatArray, s: FloatArray, t_end: float, rtol: float, atol: float):
        self.law = law
        self.shape = p.shape
        self.k = p.size
        self.ns = s.size
        y0 = np.concatenate([p.ravel(), v.ravel(), s])
        self.solver = DOP853(self._f, 0.0, y0, t_end, rtol=rtol, atol=atol)
        self.steps = 0

    def _f(self, t: float, y: FloatArray) -> FloatArray:
        k = self.k
        p = y[:k].reshape(self.shape)
        v = y[k : 2 * k].reshape(self.shape)
        s = y[2 * k :]
        u, r = self.law.rates(p, v, s)
        if self.law.order == 1:
            return np.concatenate([u.ravel(), np.zeros(k), r])
        return np.concatenate([v.ravel(), u.ravel(), r])

    def advance_to(self, t: float, p: FloatArray, v: FloatArray, s: FloatArray) -> None:
        """Step until the solver passes ``t``, then write the dense-output state at ``t``."""
        solver = self.solver
        while solver.t < t and solver.status == "running":
            solver.step()
            self.steps += 1
        if solver.status == "failed":
            raise FloatingPointError(f"the adaptive integrator failed at t = {solver.t:.6g}: step size too small")
        y = solver.dense_output()(t) if solver.t != t and solver.t_old is not None else solver.y
        k = self.k
        p[...] = y[:k].reshape(self.shape)
        v[...] = y[k : 2 * k].reshape(self.shape)
        s[...] = y[2 * k :]
        if self.law.order == 1:
            v[...] = self.law.rates(p, v, s)[0]
