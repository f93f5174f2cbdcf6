"""Compiled (numba) network: one tick of every link and clock, and whole runs of the ideal plant
under an imperfect network (network tick, per-agent law, exact held-input integration, error
trace) without Python between steps. :class:`testbed.sensing.network.Network` is the numpy
reference; ``tests/test_sensing.py`` checks the two against each other.

Random numbers are drawn where they are needed (a dropout uniform for each link due at a tick,
noise for each delivered measurement, jitter for each agent whose clock fires) from the
counter-based streams of :mod:`testbed.sensing.counter_rng`, keyed from the run's seed: the
numpy network computes the same numbers for the same (tick, link).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from testbed.jit import HAVE_NUMBA, needs_numba
from testbed.sensing.counter_rng import normals_into, uniform_one

if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _net_tick(j, p, v, hist, held, seen, info, in_range, next_tick, fired, vmeas,  # type: ignore[no-untyped-def]
                  tails_l, heads_l, period, delay, dropout, noise, reach, bias, hc, hs, vel_noise, clock_period,
                  jitter, keys, work, stats, events):
        """One base tick j in place. keys (4,) uint64: the dropout, noise, velocity-noise and jitter
        streams; work (2, 3): scratch (no allocation per tick).
        stats: [attempts, delivered, age sum, age count, events, max age].
        events (cap, 3): [tick, link, now inside] of range changes (stats[4] of them)."""
        H = hist.shape[0]
        n, m = p.shape
        slot = j % H
        for i in range(n):
            for d in range(m):
                hist[slot, i, d] = p[i, d]
        L = period.shape[0]
        zz = work[0]
        nzb = work[1]
        for ln in range(L):
            # no integer division where it can be avoided (it costs more than the rest of a link)
            if period[ln] != 1 and j % period[ln] != 0:
                continue
            src = j - delay[ln]
            if src < 0:
                src = 0
                sl = 0
            else:
                sl = slot - delay[ln]  # src % H, as delay < H
                if sl < 0:
                    sl += H
            t = tails_l[ln]
            h = heads_l[ln]
            r2 = 0.0
            for d in range(m):
                zz[d] = hist[sl, t, d] - hist[sl, h, d]
                r2 += zz[d] * zz[d]
            stats[0] += 1.0
            # the distance only where a range or a bias needs it (an unlimited range holds any finite r2)
            need = reach[ln] != math.inf or bias[ln] != 0.0
            dist = math.sqrt(r2) if need else 0.0
            inside = dist <= reach[ln] if need else r2 == r2
            if inside != in_range[ln]:
                c = int(stats[4])
                if c < events.shape[0]:
                    events[c, 0] = j
                    events[c, 1] = ln
                    events[c, 2] = 1 if inside else 0
                stats[4] += 1.0
                in_range[ln] = inside
            if not inside:
                seen[ln] = 0.0
                info[ln] = -1
                for d in range(m):
                    held[ln, d] = 0.0
                continue
            if dropout[ln] > 0.0 and uniform_one(keys[0], j, L, ln) < dropout[ln]:
                continue
            if bias[ln] != 0.0:
                scale = 1.0 + bias[ln] / max(dist, 1e-300)
                for d in range(m):
                    zz[d] = zz[d] * scale
            if hs[ln] != 0.0 or hc[ln] != 1.0:
                x = hc[ln] * zz[0] - hs[ln] * zz[1]
                y = hs[ln] * zz[0] + hc[ln] * zz[1]
                zz[0] = x
                zz[1] = y
            if noise[ln] > 0.0:
                normals_into(keys[1], j, L, ln, m, nzb)
                for d in range(m):
                    held[ln, d] = zz[d] + nzb[d] * noise[ln]
            else:
                for d in range(m):
                    held[ln, d] = zz[d]
            seen[ln] = 1.0
            info[ln] = src
            stats[1] += 1.0
        for ln in range(info.shape[0]):
            if info[ln] >= 0:
                age = j - info[ln]
                stats[2] += age
                stats[3] += 1.0
                if age > stats[5]:
                    stats[5] = age
        for i in range(n):
            fired[i] = next_tick[i] <= j
            if fired[i]:
                step = clock_period[i]
                if jitter > 0:
                    step += math.floor(uniform_one(keys[3], j, n, i) * (2 * jitter + 1)) - jitter
                if step < 1:
                    step = 1
                next_tick[i] = j + step
            if vel_noise[i] > 0.0:
                normals_into(keys[2], j, n, i, m, nzb)
                for d in range(m):
                    vmeas[i, d] = v[i, d] + nzb[d] * vel_noise[i]
            else:
                for d in range(m):
                    vmeas[i, d] = v[i, d]

    net_tick_kernel: Callable[..., None] = _net_tick
else:  # pragma: no cover - exercised only without the dependency

    net_tick_kernel = needs_numba("the compiled network")
