"""The compiled held-input ideal plant: exact double (or single) integrators under inputs held
between an agent's guidance ticks, the network ticking inside the same call
(:func:`testbed.sensing.kernels.net_tick_kernel`), so a whole run is one call. The numpy reference
is :class:`testbed.plants.ideal.sampled.SampledPlant` stepping its :class:`testbed.sensing.network.Network`.
"""

from __future__ import annotations

from collections.abc import Callable

from testbed.jit import HAVE_NUMBA, needs_numba
from testbed.plants.ideal.kernels import rates_view_kernel, trace_observe
from testbed.sensing.kernels import net_tick_kernel

if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _sampled_steps(p, v, s, uh, dsh, dt, nsteps, step0, k, trace, net, law, zt, zh, ut, ds):  # type: ignore[no-untyped-def]
        """``nsteps`` exact held-input steps from step ``step0``, the network (``net``: the
        (state, links, acc) of :func:`net_tick_kernel`) ticking every ``k`` steps; only the agents
        whose clock fires evaluate the law."""
        state, links, acc = net
        held, seen, vmeas, fired = state[1], state[2], state[7], state[6]
        (k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah) = law
        n, m = p.shape
        E = tails.shape[0]
        ns = s.shape[0]
        for it in range(nsteps):
            for i in range(n):
                for d in range(m):
                    if k_order == 2:
                        p[i, d] += dt * v[i, d] + (0.5 * dt * dt) * uh[i, d]
                        v[i, d] += dt * uh[i, d]
                    else:
                        v[i, d] = uh[i, d]
                        p[i, d] += dt * uh[i, d]
            for q in range(ns):
                s[q] += dt * dsh[q]
            step = step0 + it + 1
            trace_observe(p, tails, heads, d2h, trace, step)
            if step % k == 0:
                net_tick_kernel(step // k, p, v, state, links, acc)
                rates_view_kernel(held[:E], held[E:], vmeas, s, seen[:E], seen[E:], fired, k_code, k_order, tails,
                                  heads, d2h, mu, c1, c2, kappa, sign, At, Ah, ut, ds)
                for i in range(n):
                    if fired[i]:
                        for d in range(m):
                            uh[i, d] = ut[i, d]
                for q in range(ns):
                    if fired[tails[q]]:
                        dsh[q] = ds[q]
                if k_order == 1:
                    for i in range(n):
                        for d in range(m):
                            v[i, d] = uh[i, d]

    sampled_steps_kernel: Callable[..., None] = _sampled_steps
else:  # pragma: no cover - exercised only without the dependency

    sampled_steps_kernel = needs_numba("the compiled held-input plant")
