"""The ideal plant: exact double integrators (single integrators for first-order laws) with the
law in the loop, integrated by compiled kernels where they cover the law, else by numpy."""

from __future__ import annotations

import numpy as np

from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Law
from testbed.jit import HAVE_NUMBA
from testbed.metrics.trace import ErrorTrace
from testbed.plants.ideal.integrators import AdaptiveIntegrator, IntegratorName, rk4_steps, semi_implicit_steps
from testbed.plants.ideal.kernels import ErrorObserver, KernelLaw, fast_rates, kernel_law, step_kernel


def compiled_form(law: Law, integrator: str, backend: str) -> KernelLaw | None:
    """The kernel form the ideal plant uses for ``law`` (None: the numpy integrators)."""
    if integrator == "adaptive" or backend == "numpy" or not HAVE_NUMBA:
        return None
    return kernel_law(law)


def why_not_compiled(law: Law, integrator: str) -> str:
    """Why ``sim.backend: compiled`` cannot run ``law`` (for the error message)."""
    if not HAVE_NUMBA:
        return "numba is not installed"
    if integrator == "adaptive":
        return "the adaptive integrator runs on numpy"
    return f"law {law.name} has no compiled form here"


class IdealPlant:
    """Exact integrators of the law; p, v (n, m) in m and m/s, s the law's state.

    Every state on the ``dt`` grid is observed into ``trace`` (the shape error's full-rate trace).
    """

    def __init__(self, law: Law, p0: FloatArray, v0: FloatArray, dt: float, integrator: IntegratorName,
                 duration: float, rtol: float = 1e-9, atol: float = 1e-9, backend: str = "auto"):
        self.law = law
        self.kernel = compiled_form(law, integrator, backend)
        if backend == "compiled" and self.kernel is None:
            raise ValueError(f"sim.backend compiled is not available: {why_not_compiled(law, integrator)}")
        self.backend = "compiled" if self.kernel is not None else "numpy"
        self.law_rates = fast_rates(law) if self.kernel is not None else law.rates
        # resolved once: the twin of a vehicle run advances every guidance period
        self._step_kernel = None if self.kernel is None else step_kernel(integrator)
        self.dt = dt
        self.integrator = integrator
        self.p = np.array(p0, dtype=np.float64)
        self.v = np.array(v0, dtype=np.float64)
        self.s = law.initial_state().astype(np.float64)
        if law.order == 1:
            self.v[...] = law.rates(self.p, self.v, self.s)[0]
        self.trace = ErrorTrace(squared_errors(relative_positions(self.p, law.formation.graph),
                                               law.formation.d2_head))
        self._observe = ErrorObserver(law, self.trace.buf)
        self._observe(self.p, 0)
        self.steps = 0
        self.solver_steps = 0
        self._adaptive = (
            AdaptiveIntegrator(law, self.p, self.v, self.s, duration * (1 + 1e-12), rtol, atol, dt,
                               self._observe_many)
            if integrator == "adaptive"
            else None
        )

    def _observe_many(self, steps: np.ndarray, p: FloatArray) -> None:
        f = self.law.formation
        self.trace.observe_many(steps, squared_errors(relative_positions(p, f.graph), f.d2_head))

    def advance_to(self, step: int) -> None:
        k = step - self.steps
        if k <= 0:
            return
        if self._adaptive is not None:
            self._adaptive.advance_to(step * self.dt, self.p, self.v, self.s)
            self.solver_steps = self._adaptive.steps
        elif self._step_kernel is not None:
            assert self.kernel is not None
            self._step_kernel(self.p, self.v, self.s, self.dt, k, self.steps, self.trace.buf, *self.kernel.args)
            self.solver_steps += k
        elif self.integrator == "rk4":
            rk4_steps(self.law, self.p, self.v, self.s, self.dt, k, self._observe, self.steps)
            self.solver_steps += k
        else:
            semi_implicit_steps(self.law, self.p, self.v, self.s, self.dt, k, self._observe, self.steps)
            self.solver_steps += k
        self.steps = step

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.p, self.v, self.s

    def state_after(self, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The state (p, v, s) ``dt`` seconds past the current one (0 <= dt, less than a step): one
        step of the fixed-step integrator on copies, observed nowhere; the plant does not move."""
        p, v, s = self.p.copy(), self.v.copy(), self.s.copy()
        if dt <= 0.0:
            return p, v, s
        if self._adaptive is not None:
            raise ValueError("state_after needs a fixed-step integrator")
        if self._step_kernel is not None:
            assert self.kernel is not None
            scratch = self.trace.buf.copy()  # the kernel observes into it; the plant's trace is untouched
            self._step_kernel(p, v, s, dt, 1, self.steps, scratch, *self.kernel.args)
        elif self.integrator == "rk4":
            rk4_steps(self.law, p, v, s, dt, 1)
        else:
            semi_implicit_steps(self.law, p, v, s, dt, 1)
        return p, v, s

    def extras(self) -> dict[str, FloatArray]:
        return {}

    def fault(self) -> str | None:
        return None

    def summary(self) -> dict[str, object]:
        return {"integrator": self.integrator, "backend": self.backend, "solver_steps": self.solver_steps}
