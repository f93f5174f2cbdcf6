"""Compiled (numba) network: one tick of every link and clock. :class:`testbed.sensing.network.Network`
is the numpy reference; ``tests/test_sensing.py`` checks the two against each other.

A tick does the bookkeeping of every link due (range, dropout, ages), and the measurement
itself (the delayed relative position, interpolated between base ticks, biased, rotated by the
measurer's heading error, noisy) only when the measuring agent's clock fires (or
before its truth would leave the ring buffer, or when the state is read out: :func:`flush_kernel`).
A measurement is a pure function of its tick and link, so doing it late gives the very numbers
the eager numpy reference holds, and one overwritten before its agent used it costs nothing.

Random numbers are drawn where they are needed (a dropout uniform for each link due at a tick,
jitter for each agent whose clock fires, noise for each measurement made) from the
counter-based streams of :mod:`testbed.sensing.counter_rng`, keyed from the run's seed: the
numpy network computes the same numbers for the same (tick, link).

Arguments are grouped as :meth:`Network.state_args` gives them:

- ``state``: hist (H, n, m) ring buffer of true positions; held (2E, m) measurements; seen (2E,);
  src (2E,) int the tick j - delay of the truth behind each held value (NONE: none; the truth
  is at src - frac, and before the start at 0); in_range (2E,) bool;
  next_tick (n,); fired (n,) bool; vmeas (n, m) measured own velocities; pend (2E,) tick of a
  delivered measurement not yet made (NONE: none); last (1,) the latest tick; vhist (H, n, m)
  true velocities and vheld (2E, m) measured relative velocities, for a law that uses them, else
  None: numba then compiles a tick in which the velocity helpers are empty (their ``is None``
  branches are pruned at compile time), so the shipped laws pay nothing for them.
- ``links``: link_tail, link_head (2E,) agents; own_ptr (n + 1,), own_links (2E,) each agent's
  links (the tick visits them agent by agent; range events are sorted back when read out);
  period, delay (2E,) ticks; frac (2E,) the latency's fraction of a tick; dropout, noise, reach,
  bias, hc, hs (2E,); vel_noise (n,); clock_period (n,); jitter, gap ticks (a held
  measurement older than ``gap`` ticks is made at once); keys (5,) uint64 streams (dropout, noise,
  velocity noise, jitter, relative-velocity noise); rv_noise (2E,) relative-velocity noise.
- ``acc``: work (3, 3) scratch; stats [attempts, delivered, age sum, age count, events, max age];
  events (cap, 3) [tick, link, now inside] of range changes (stats[4] of them).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from testbed.jit import HAVE_NUMBA, needs_numba
from testbed.sensing.counter_rng import normals_into, uniform_one

NONE = 2 ** 62  # no tick: far beyond any, and the arithmetic on ticks stays exact

if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _relative(hist, hi, t, h, fr, zz):  # type: ignore[no-untyped-def]
        """zz[:m] = p_t - p_h at the buffer's slot ``hi`` moved ``fr`` of the way to the slot
        before it (linear between two base ticks); returns |zz|²."""
        m = hist.shape[2]
        for d in range(m):
            zz[d] = hist[hi, t, d] - hist[hi, h, d]
        if fr != 0.0:
            lo = hi - 1 if hi > 0 else hist.shape[0] - 1
            for d in range(m):
                zz[d] += fr * ((hist[lo, t, d] - hist[lo, h, d]) - zz[d])
        r2 = 0.0
        for d in range(m):
            r2 += zz[d] * zz[d]
        return r2

    @numba.njit(cache=True)
    def _rotate(c, s, zz):  # type: ignore[no-untyped-def]
        """zz[:2] rotated by the angle of cosine c and sine s (a measurer's heading error)."""
        x = c * zz[0] - s * zz[1]
        y = s * zz[0] + c * zz[1]
        zz[0] = x
        zz[1] = y

    @numba.njit(cache=True)
    def _store_velocities(vhist, slot, v):  # type: ignore[no-untyped-def]
        """vhist[slot] = v (n, m); nothing without a velocity history (None)."""
        if vhist is None:
            return
        n, m = v.shape
        for i in range(n):
            for d in range(m):
                vhist[slot, i, d] = v[i, d]

    @numba.njit(cache=True)
    def _clear_velocity(vheld, ln):  # type: ignore[no-untyped-def]
        if vheld is None:
            return
        for d in range(vheld.shape[1]):
            vheld[ln, d] = 0.0

    @numba.njit(cache=True)
    def _measure_velocity(vhist, vheld, ln, hi, t, h, fr, c, s, key, jm, L, std, ww, nzb):  # type: ignore[no-untyped-def]
        """vheld[ln]: the relative velocity of link ln's measurement at tick jm (the truth at the
        slot ``hi`` moved ``fr`` towards the one before, as its relative position), rotated by
        the heading (c, s), plus noise of std ``std`` from the stream ``key``; no range bias (that
        is a distance's). Nothing without a velocity history (None)."""
        if vhist is None:
            return
        m = vheld.shape[1]
        _relative(vhist, hi, t, h, fr, ww)
        if s != 0.0 or c != 1.0:
            _rotate(c, s, ww)
        if std > 0.0:
            normals_into(key, jm, L, ln, m, nzb)
            for d in range(m):
                ww[d] += nzb[d] * std
        for d in range(m):
            vheld[ln, d] = ww[d]

    @numba.njit(cache=True)
    def _net_tick(j, p, v, state, links, acc, flush=False):  # type: ignore[no-untyped-def]
        """One base tick j in place, with the true state p, v (n, m): the bookkeeping of every link,
        the clocks, the measured velocities, and the measurements of the agents whose clock fires
        (the others may wait). With ``flush``, only make every pending measurement (j: the latest
        tick; p, v unused)."""
        hist, held, seen, src, in_range, next_tick, fired, vmeas, pend, last, vhist, vheld = state
        (link_tail, link_head, own_ptr, own_links, period, delay, frac, dropout, noise, reach, bias, hc, hs,
         vel_noise, clock_period, jitter, gap, keys, rv_noise) = links
        work, stats, events = acc
        H = hist.shape[0]
        n, m = vmeas.shape
        slot = j % H
        if not flush:
            last[0] = j
            for i in range(n):
                for d in range(m):
                    hist[slot, i, d] = p[i, d]
            _store_velocities(vhist, slot, v)
        L = period.shape[0]
        zz = work[0]
        nzb = work[1]
        ww = work[2]
        attempts = 0
        delivered = 0
        age_sum = 0.0
        age_count = 0
        age_max = stats[5]
        # agent by agent (each agent's links together), so that whether its clock fires is one
        # well-predicted branch for all of them
        for i in range(n):
            f = flush or next_tick[i] <= j
            if not flush:
                fired[i] = f
            if f and not flush:
                step = clock_period[i]
                if jitter > 0:
                    step += math.floor(uniform_one(keys[3], j, n, i) * (2 * jitter + 1)) - jitter
                if step < 1:
                    step = 1
                next_tick[i] = j + step
            for q in range(own_ptr[i], own_ptr[i + 1]):
                ln = own_links[q]
                # no integer division where it can be avoided (it costs more than the rest of a link)
                if not flush and (period[ln] == 1 or j % period[ln] == 0):
                    attempts += 1
                    inside = True
                    if reach[ln] != math.inf:
                        hi = slot - delay[ln]
                        if hi < 0:
                            hi += H
                        r2 = _relative(hist, hi, link_tail[ln], link_head[ln], frac[ln], zz)
                        inside = math.sqrt(r2) <= reach[ln]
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
                            src[ln] = NONE
                            pend[ln] = NONE
                            for d in range(m):
                                held[ln, d] = 0.0
                            _clear_velocity(vheld, ln)
                    ok = 1 if inside else 0
                    if dropout[ln] != 0.0:
                        ok *= int(uniform_one(keys[0], j, L, ln) >= dropout[ln])
                    # arithmetic, not branches: a dropout is a coin the branch predictor cannot learn
                    pend[ln] += ok * (j - pend[ln])
                    src[ln] += ok * (j - delay[ln] - src[ln])
                    seen[ln] += ok * (1.0 - seen[ln])
                    delivered += ok
                # used now, or its truth is about to leave the buffer (never true for NONE)
                if (f or j - pend[ln] >= gap) and pend[ln] != NONE:
                    jm = pend[ln]
                    hi = slot - (j - jm) - delay[ln]
                    if hi < 0:
                        hi += H
                    t = link_tail[ln]
                    h = link_head[ln]
                    # _relative written out: calling it here made the lossy n = 100 run 5 % slower
                    for d in range(m):
                        zz[d] = hist[hi, t, d] - hist[hi, h, d]
                    if frac[ln] != 0.0:
                        lo = hi - 1 if hi > 0 else H - 1
                        for d in range(m):
                            zz[d] += frac[ln] * ((hist[lo, t, d] - hist[lo, h, d]) - zz[d])
                    if bias[ln] != 0.0:
                        r2 = 0.0
                        for d in range(m):
                            r2 += zz[d] * zz[d]
                        scale = 1.0 + bias[ln] / max(math.sqrt(r2), 1e-300)
                        for d in range(m):
                            zz[d] = zz[d] * scale
                    if hs[ln] != 0.0 or hc[ln] != 1.0:
                        _rotate(hc[ln], hs[ln], zz)
                    if noise[ln] > 0.0:
                        normals_into(keys[1], jm, L, ln, m, nzb)
                        for d in range(m):
                            held[ln, d] = zz[d] + nzb[d] * noise[ln]
                    else:
                        for d in range(m):
                            held[ln, d] = zz[d]
                    _measure_velocity(vhist, vheld, ln, hi, t, h, frac[ln], hc[ln], hs[ln], keys[4], jm, L,
                                      rv_noise[ln], ww, nzb)
                    pend[ln] = NONE
                if not flush and src[ln] != NONE:
                    age = j - max(src[ln] - frac[ln], 0.0)
                    age_sum += age
                    age_count += 1
                    if age > age_max:
                        age_max = age
            if flush:
                continue
            if vel_noise[i] > 0.0:
                normals_into(keys[2], j, n, i, m, nzb)
                for d in range(m):
                    vmeas[i, d] = v[i, d] + nzb[d] * vel_noise[i]
            else:
                for d in range(m):
                    vmeas[i, d] = v[i, d]
        stats[0] += attempts
        stats[1] += delivered
        stats[2] += age_sum
        stats[3] += age_count
        stats[5] = age_max

    @numba.njit(cache=True)
    def _flush(state, links, acc):  # type: ignore[no-untyped-def]
        """Make every measurement still pending (before ``held`` is read out)."""
        vmeas, last = state[7], state[9]
        _net_tick(last[0], vmeas, vmeas, state, links, acc, True)

    net_tick_kernel: Callable[..., None] = _net_tick
    flush_kernel: Callable[..., None] = _flush
else:  # pragma: no cover - exercised only without the dependency

    net_tick_kernel = flush_kernel = needs_numba("the compiled network")
