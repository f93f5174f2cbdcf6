"""The network at run time: what each agent has measured of its edges, tick by tick.

At every base tick the true positions are pushed into a ring buffer. A link due to measure (every
``period`` ticks) reads the relative position its latency ago, linear between the two base ticks
around that time (before the start: the initial state, as if the formation had rested there); out of range
the edge is lost to it (its term drops out until it is back in range); otherwise the
measurement is dropped with probability ``dropout`` (the last one held, its age growing) or
delivered: biased in range, rotated by the measurer's heading error, plus noise. The agents
whose clock fires at the tick then evaluate the law.

The compiled kernels (:mod:`testbed.sensing.kernels`) do this where numba is; the numpy path
here is their reference (the same numbers: each kind of random draw has its own counter-based
stream, :mod:`testbed.sensing.counter_rng`, so a number depends only on its tick and link or agent
and is drawn only where it is used).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from guidance.graph import FloatArray, Graph
from guidance.views import View
from testbed.jit import HAVE_NUMBA
from testbed.sensing.counter_rng import normals, stream_key, uniform_at
from testbed.sensing.kernels import NONE, flush_kernel, net_tick_kernel
from testbed.sensing.links import Links

EVENTS_CAP = 4096  # range events kept per kernel call before they are read out
MAX_WAIT = 64  # base ticks a delivered measurement may wait for its agent's clock before it is made


def rotation(heading: FloatArray, m: int) -> FloatArray:
    """(k, m, m) rotations by ``heading`` (k,) rad about +z (in the plane for m = 2): what an agent
    with that compass error does to every relative position it measures."""
    c, s = np.cos(heading), np.sin(heading)
    R = np.zeros((heading.shape[0], m, m))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1] = c, -s, s, c
    if m == 3:
        R[:, 2, 2] = 1.0
    return R


class Network:
    """Each agent's held measurement of each of its edges and its guidance clock.

    ``tick(j, p, v)`` advances to base tick j with the true state p, v (n, m) and returns the
    :class:`View`; ``fired`` (n,) bool says which agents' guidance runs at this tick.
    """

    def __init__(self, links: Links, graph: Graph, p0: FloatArray, rng: np.random.Generator,
                 compiled: bool | None = None, v0: FloatArray | None = None):
        """``v0`` (n, m): the initial velocities, given only for a law that uses relative velocities
        (the network then keeps their history and measures them with each relative position)."""
        self.links = links
        self.compiled = HAVE_NUMBA if compiled is None else compiled
        n, m = p0.shape
        E = graph.num_edges
        self.n, self.m, self.E = n, m, E
        # the dropout, noise, velocity-noise, jitter and relative-velocity-noise streams (a spawned
        # child depends only on its index: the first four are what they were before the fifth)
        self.keys = np.array([stream_key(r) for r in rng.spawn(5)], dtype=np.uint64)
        self.tails = np.asarray(graph.tails, dtype=np.int64)
        self.heads = np.asarray(graph.heads, dtype=np.int64)
        self.link_tail = np.concatenate([self.tails, self.tails])
        self.link_head = np.concatenate([self.heads, self.heads])
        # a delivered measurement waits at most `gap` ticks to be made (its agent's next clock
        # tick, usually): the buffer keeps the truth that long beyond the latency
        self.gap = int(min(links.clock_period.max(initial=1) + links.jitter, MAX_WAIT))
        self.H = int(links.delay.max(initial=0)) + self.gap + 2
        self.hist = np.repeat(np.asarray(p0, dtype=np.float64)[None], self.H, axis=0)
        self.held = np.zeros((2 * E, m))
        # None unless used: the compiled tick then has no velocity code at all
        self.vhist: FloatArray | None = None
        self.vheld: FloatArray | None = None
        if v0 is not None:
            self.vhist = np.repeat(np.asarray(v0, dtype=np.float64)[None], self.H, axis=0)
            self.vheld = np.zeros((2 * E, m))
        self.seen = np.zeros(2 * E)
        self.src = np.full(2 * E, NONE, dtype=np.int64)  # tick j - delay of the truth behind each held value
        self.pending = np.full(2 * E, NONE, dtype=np.int64)  # compiled path: delivered, not yet made
        self._last = np.zeros(1, dtype=np.int64)  # the latest tick the compiled path saw
        self.in_range = np.ones(2 * E, dtype=bool)
        heading = links.heading[links.measurer]
        self.hc, self.hs = np.cos(heading), np.sin(heading)
        self.link_bias = links.bias[links.measurer].astype(np.float64)
        order = np.argsort(links.measurer, kind="stable")
        self.own_links = order.astype(np.int64)
        self.own_ptr = np.searchsorted(links.measurer[order], np.arange(n + 1)).astype(np.int64)
        self.next_tick = links.phase.astype(np.int64).copy()
        self.fired = np.zeros(n, dtype=bool)
        self.v_meas = np.zeros((n, m))
        self.work = np.zeros((3, 3))
        self.stats = np.zeros(6)  # attempts, delivered, age sum, age count, range events, max age (ticks)
        self.events_buf = np.zeros((EVENTS_CAP, 3), dtype=np.int64)
        self.events: list[dict[str, Any]] = []
        self.edge_names = graph.edge_names()
        a = links.record_agent
        as_tail, as_head = np.flatnonzero(self.tails == a), np.flatnonzero(self.heads == a)
        self._rec_rows = np.concatenate([as_tail, E + as_head])
        self._rec_other = np.concatenate([self.heads[as_tail], self.tails[as_head]])
        self._rec_sign = np.concatenate([-np.ones(as_tail.shape[0]), np.ones(as_head.shape[0])])[:, None]

    # --- state ---------------------------------------------------------------------------------

    def state_args(self) -> tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...]]:
        """(state, links, acc) as :mod:`testbed.sensing.kernels` takes them."""
        L = self.links
        state = (self.hist, self.held, self.seen, self.src, self.in_range, self.next_tick, self.fired,
                 self.v_meas, self.pending, self._last, self.vhist, self.vheld)
        links = (self.link_tail, self.link_head, self.own_ptr, self.own_links, L.period, L.delay, L.delay_frac,
                 L.dropout, L.noise, L.range, self.link_bias, self.hc, self.hs, L.velocity_noise, L.clock_period,
                 L.jitter, self.gap, self.keys, L.relative_velocity_noise)
        return state, links, (self.work, self.stats, self.events_buf)

    # --- one tick -------------------------------------------------------------------------------

    def view(self) -> View:
        E = self.E
        if self.vheld is None:
            return View(self.held[:E], self.held[E:], self.v_meas, self.seen[:E], self.seen[E:])
        return View(self.held[:E], self.held[E:], self.v_meas, self.seen[:E], self.seen[E:],
                    self.vheld[:E], self.vheld[E:])

    def tick(self, j: int, p: FloatArray, v: FloatArray) -> View:
        """Advance to base tick j (called once per tick, in order) and return every agent's view."""
        if self.compiled:
            net_tick_kernel(j, np.ascontiguousarray(p), np.ascontiguousarray(v), *self.state_args())
            self.sync()
        else:
            self._tick_numpy(j, p, v)
        return self.view()

    def sync(self) -> None:
        """After compiled ticks: make every measurement still pending and read the range events."""
        if self.compiled:
            flush_kernel(*self.state_args())
        self.read_events()

    def _tick_numpy(self, j: int, p: FloatArray, v: FloatArray) -> None:
        L = self.links
        n, m = self.n, self.m
        self.hist[j % self.H] = p
        if self.vhist is not None:
            self.vhist[j % self.H] = v
        rows = np.flatnonzero((j % L.period) == 0)
        if rows.shape[0]:
            self._measure(j, rows)
        held = self.src != NONE
        if held.any():
            age = j - np.maximum(self.src[held] - L.delay_frac[held], 0.0)
            self.stats[2] += float(age.sum())
            self.stats[3] += age.shape[0]
            self.stats[5] = max(self.stats[5], float(age.max()))
        self.fired[...] = self.next_tick <= j
        if self.fired.any():
            step = L.clock_period[self.fired]
            if L.jitter:
                jt = uniform_at(int(self.keys[3]), j, n, np.flatnonzero(self.fired))
                offset = np.floor(jt * (2 * L.jitter + 1)).astype(np.int64) - L.jitter
                step = np.maximum(1, step + offset)
            self.next_tick[self.fired] = j + step
        self.v_meas[...] = v
        noisy = np.flatnonzero(L.velocity_noise > 0)
        if noisy.shape[0]:
            self.v_meas[noisy] += normals(int(self.keys[2]), j, n, noisy, m) * L.velocity_noise[noisy, None]

    def _relative(self, hist: FloatArray, j: int, rows: np.ndarray) -> FloatArray:
        """(r, m) relative positions (``hist`` the positions' ring buffer; the velocities': relative
        velocities) each link in ``rows`` sees at tick j: the truth its latency ago, linear between
        the two base ticks around that time."""
        L = self.links
        r = np.arange(rows.shape[0])
        tail, head = self.link_tail[rows], self.link_head[rows]
        hi = hist[(j - L.delay[rows]) % self.H]  # (r, n, m); before the start: the initial state
        z = hi[r, tail] - hi[r, head]
        fr = np.flatnonzero(L.delay_frac[rows] != 0.0)
        if fr.shape[0]:
            lo = hist[(j - L.delay[rows[fr]] - 1) % self.H]
            q = np.arange(fr.shape[0])
            z[fr] += L.delay_frac[rows[fr], None] * ((lo[q, tail[fr]] - lo[q, head[fr]]) - z[fr])
        return np.asarray(z, dtype=np.float64)

    def _measure(self, j: int, rows: np.ndarray) -> None:
        L = self.links
        E2 = 2 * self.E
        z = self._relative(self.hist, j, rows)
        self.stats[0] += rows.shape[0]
        dist = np.sqrt(np.einsum("ij,ij->i", z, z))
        inside = np.isinf(L.range[rows]) | (dist <= L.range[rows])
        changed = inside != self.in_range[rows]
        for row, now_in in zip(rows[changed].tolist(), inside[changed].tolist(), strict=True):  # rare: events only
            self._event(j, row, now_in)
        self.in_range[rows] = inside
        lost = rows[~inside]
        self.seen[lost] = 0.0
        self.held[lost] = 0.0
        if self.vheld is not None:
            self.vheld[lost] = 0.0
        self.src[lost] = NONE
        ok = inside.copy()
        lossy = np.flatnonzero(inside & (L.dropout[rows] > 0))
        if lossy.shape[0]:
            ok[lossy] = uniform_at(int(self.keys[0]), j, E2, rows[lossy]) >= L.dropout[rows[lossy]]
        rows, z, dist = rows[ok], z[ok], dist[ok]
        z = z * (1.0 + self.link_bias[rows] / np.maximum(dist, 1e-300))[:, None]
        self.held[rows] = self._rotated_noisy(z, j, rows, 1, L.noise)
        if self.vhist is not None and self.vheld is not None:  # the same measurement's ż: no bias (a range's)
            self.vheld[rows] = self._rotated_noisy(self._relative(self.vhist, j, rows), j, rows, 4,
                                                   L.relative_velocity_noise)
        self.seen[rows] = 1.0
        self.src[rows] = j - L.delay[rows]
        self.stats[1] += rows.shape[0]

    def _rotated_noisy(self, z: FloatArray, j: int, rows: np.ndarray, stream: int, std: FloatArray) -> FloatArray:
        """z (r, m) of the links ``rows`` rotated by their measurer's heading error, plus noise of
        std ``std`` (2E,) from the stream ``keys[stream]``."""
        c, s = self.hc[rows], self.hs[rows]
        x, y = c * z[:, 0] - s * z[:, 1], s * z[:, 0] + c * z[:, 1]
        z[:, 0], z[:, 1] = x, y
        noisy = np.flatnonzero(std[rows] > 0)
        if noisy.shape[0]:
            z[noisy] += normals(int(self.keys[stream]), j, 2 * self.E, rows[noisy], self.m) * std[rows[noisy], None]
        return z

    def _event(self, j: int, row: int, now_in: bool) -> None:
        self.events.append({"time": j * self.links.tick, "edge": self.edge_names[int(self.links.edge[row])],
                            "agent": int(self.links.measurer[row]) + 1, "event": "back in range" if now_in else "lost"})

    def read_events(self) -> None:
        """Move the kernel's range events into ``events``."""
        count = int(self.stats[4])
        if count == 0:
            return
        rows = self.events_buf[:min(count, EVENTS_CAP)]
        rows = rows[np.lexsort((rows[:, 1], rows[:, 0]))]  # by tick, then link, as the numpy path finds them
        for j, row, now_in in rows.tolist():
            self._event(j, row, bool(now_in))
        self.stats[4] = 0.0

    # --- what a run reports ---------------------------------------------------------------------

    def summary(self) -> dict[str, object]:
        """The summary's ``network`` block: ages in s."""
        tick = self.links.tick
        st = self.stats
        return {
            "delivered_fraction": st[1] / st[0] if st[0] else 1.0,
            "mean_age": st[2] / st[3] * tick if st[3] else 0.0,
            "max_age": st[5] * tick,
            "measurements": int(st[0]),
            "lost_edges": self.events,
            "out_of_range_at_end": int((~self.in_range).sum()),
        }

    def recorded(self, p: FloatArray) -> dict[str, FloatArray]:
        """The recorded agent's measured and true neighbour positions (d, m) and seen flags (d,):
        where it believes each neighbour is (its position plus what it measured), and where it is."""
        rows = self._rec_rows
        believed = p[self.links.record_agent] + self._rec_sign * self.held[rows]  # z = p_tail - p_head
        return {"sensed_neighbours": believed, "true_neighbours": p[self._rec_other],
                "sensed_seen": self.seen[rows].copy()}
