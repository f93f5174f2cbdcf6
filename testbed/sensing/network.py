"""The network at run time: what each agent has measured of its edges, tick by tick.

At every base tick the true positions are pushed into a ring buffer of the last ``max(delay)+1``
ticks. A link due to measure (every ``period`` ticks) reads the relative position its latency
ago (before the start: the initial state, as if the formation had rested there); out of range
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
from testbed.sensing.kernels import net_tick_kernel
from testbed.sensing.links import Links

EVENTS_CAP = 4096  # range events kept per kernel call before they are read out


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
                 compiled: bool | None = None):
        self.links = links
        self.compiled = HAVE_NUMBA if compiled is None else compiled
        n, m = p0.shape
        E = graph.num_edges
        self.n, self.m, self.E = n, m, E
        # the dropout, noise, velocity-noise and jitter streams
        self.keys = np.array([stream_key(r) for r in rng.spawn(4)], dtype=np.uint64)
        self.tails = np.asarray(graph.tails, dtype=np.int64)
        self.heads = np.asarray(graph.heads, dtype=np.int64)
        self.link_tail = np.concatenate([self.tails, self.tails])
        self.link_head = np.concatenate([self.heads, self.heads])
        self.H = int(links.delay.max(initial=0)) + 1
        self.hist = np.repeat(np.asarray(p0, dtype=np.float64)[None], self.H, axis=0)
        self.held = np.zeros((2 * E, m))
        self.seen = np.zeros(2 * E)
        self.info_tick = np.full(2 * E, -1, dtype=np.int64)  # tick of the truth behind the held value
        self.in_range = np.ones(2 * E, dtype=bool)
        heading = links.heading[links.measurer]
        self.hc, self.hs = np.cos(heading), np.sin(heading)
        self.link_bias = links.bias[links.measurer].astype(np.float64)
        self.next_tick = links.phase.astype(np.int64).copy()
        self.fired = np.zeros(n, dtype=bool)
        self.v_meas = np.zeros((n, m))
        self.work = np.zeros((2, 3))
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

    def state_args(self) -> tuple[Any, ...]:
        L = self.links
        return (self.hist, self.held, self.seen, self.info_tick, self.in_range, self.next_tick, self.fired,
                self.v_meas, self.link_tail, self.link_head, L.period, L.delay, L.dropout, L.noise, L.range,
                self.link_bias, self.hc, self.hs, L.velocity_noise, L.clock_period, L.jitter, self.keys,
                self.work, self.stats, self.events_buf)

    # --- one tick -------------------------------------------------------------------------------

    def view(self) -> View:
        E = self.E
        return View(self.held[:E], self.held[E:], self.v_meas, self.seen[:E], self.seen[E:])

    def tick(self, j: int, p: FloatArray, v: FloatArray) -> View:
        """Advance to base tick j (called once per tick, in order) and return every agent's view."""
        if self.compiled:
            (hist, held, seen, info, in_range, next_tick, fired, vmeas, *rest) = self.state_args()
            net_tick_kernel(j, np.ascontiguousarray(p), np.ascontiguousarray(v), hist, held, seen, info, in_range,
                            next_tick, fired, vmeas, *rest)
            self.read_events()
        else:
            self._tick_numpy(j, p, v)
        return self.view()

    def _tick_numpy(self, j: int, p: FloatArray, v: FloatArray) -> None:
        L = self.links
        n, m = self.n, self.m
        self.hist[j % self.H] = p
        rows = np.flatnonzero((j % L.period) == 0)
        if rows.shape[0]:
            self._measure(j, rows)
        held = self.info_tick >= 0
        if held.any():
            age = j - self.info_tick[held]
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

    def _measure(self, j: int, rows: np.ndarray) -> None:
        L = self.links
        E2 = 2 * self.E
        src = np.maximum(j - L.delay[rows], 0)
        past = self.hist[src % self.H]  # (r, n, m): the state each due link sees
        r = np.arange(rows.shape[0])
        z = past[r, self.link_tail[rows]] - past[r, self.link_head[rows]]
        self.stats[0] += rows.shape[0]
        dist = np.sqrt(np.einsum("ij,ij->i", z, z))
        inside = dist <= L.range[rows]
        changed = inside != self.in_range[rows]
        for row, now_in in zip(rows[changed].tolist(), inside[changed].tolist(), strict=True):  # rare: events only
            self._event(j, row, now_in)
        self.in_range[rows] = inside
        lost = rows[~inside]
        self.seen[lost] = 0.0
        self.held[lost] = 0.0
        self.info_tick[lost] = -1
        ok = inside.copy()
        lossy = np.flatnonzero(inside & (L.dropout[rows] > 0))
        if lossy.shape[0]:
            ok[lossy] = uniform_at(int(self.keys[0]), j, E2, rows[lossy]) >= L.dropout[rows[lossy]]
        rows, z, src, dist = rows[ok], z[ok], src[ok], dist[ok]
        z = z * (1.0 + self.link_bias[rows] / np.maximum(dist, 1e-300))[:, None]
        c, s = self.hc[rows], self.hs[rows]
        x, y = c * z[:, 0] - s * z[:, 1], s * z[:, 0] + c * z[:, 1]
        z[:, 0], z[:, 1] = x, y
        noisy = np.flatnonzero(L.noise[rows] > 0)
        if noisy.shape[0]:
            z[noisy] += normals(int(self.keys[1]), j, E2, rows[noisy], self.m) * L.noise[rows[noisy], None]
        self.held[rows] = z
        self.seen[rows] = 1.0
        self.info_tick[rows] = src
        self.stats[1] += rows.shape[0]

    def _event(self, j: int, row: int, now_in: bool) -> None:
        self.events.append({"time": j * self.links.tick, "edge": self.edge_names[int(self.links.edge[row])],
                            "agent": int(self.links.measurer[row]) + 1, "event": "back in range" if now_in else "lost"})

    def read_events(self) -> None:
        """Move the kernel's range events into ``events``."""
        count = int(self.stats[4])
        if count == 0:
            return
        for j, row, now_in in self.events_buf[:min(count, EVENTS_CAP)].tolist():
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
