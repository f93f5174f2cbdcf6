"""Formation laws: desired accelerations (second order) or velocities (first order).

Every law maps measured positions p (n, m) and velocities v (n, m), plus its own state s (for
the estimators, s = mu_hat (E,)), to an output (n, m) and the state's rate ds/dt. Computation is
vectorised over agents and edges: one product with a constant (n, E) or (E, n) matrix per term,
dense for small formations and sparse (CSR) for large ones.

Each agent acts on its own error only: the tail of edge k measures e_k + mu_k (it prescribes
d_k² - mu_k) and the head e_k, so u_i = -c1 v_i - c2 Σ_k b_ik z_k e_k^(i) with e^(i) the agent's
own error (this is the paper's u = -v - B̄ D_z e - S̄1 D_z mu for c1 = c2 = 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, NamedTuple, Protocol, runtime_checkable

import numpy as np
import scipy.linalg
import scipy.sparse

from guidance.analysis import assumption1_matrix, check_assumption1
from guidance.graph import FloatArray, Graph, relative_positions, squared_errors
from guidance.motion import (
    MotionParameters,
    acceleration_matrix,
    control_matrix,
    distributed_acceleration_matrix,
    velocity_matrix,
)
from guidance.views import MotionParts, View, motion_parts, motion_term, per_sample
from guidance.views import matrix_op as _matrix_op


@dataclass(frozen=True, eq=False)
class Formation:
    """A desired shape on a sensing graph, with per-edge mismatches.

    ``shape`` (n, m) desired positions in the body frame; ``mismatch`` (E,) mu_k, so the head of
    edge k prescribes d_k² = ||z*_k||² and the tail d_k² - mu_k (eq. mu).
    """

    graph: Graph
    shape: FloatArray
    mismatch: FloatArray

    def __post_init__(self) -> None:
        shape = np.array(self.shape, dtype=np.float64)
        mu = np.array(self.mismatch, dtype=np.float64)
        if shape.ndim != 2 or shape.shape[0] != self.graph.n:
            raise ValueError(f"shape must be ({self.graph.n}, m), got {shape.shape}")
        if mu.shape != (self.graph.num_edges,):
            raise ValueError(f"mismatch must have one value per edge ({self.graph.num_edges}), got {mu.shape}")
        object.__setattr__(self, "shape", shape)
        object.__setattr__(self, "mismatch", mu)

    @property
    def n(self) -> int:
        return self.graph.n

    @property
    def dimension(self) -> int:
        return int(self.shape.shape[1])

    @property
    def d2_head(self) -> FloatArray:
        """The heads' prescribed squared distances d_k² (E,)."""
        z = relative_positions(self.shape, self.graph)
        d2: FloatArray = np.einsum("ij,ij->i", z, z)
        return d2

    @property
    def d2_tail(self) -> FloatArray:
        """The tails' prescribed squared distances d_k² - mu_k (E,)."""
        return self.d2_head - self.mismatch

    @property
    def d_head(self) -> FloatArray:
        return np.sqrt(self.d2_head)


@runtime_checkable
class Law(Protocol):
    """What the simulation loop needs of a law."""

    @property
    def name(self) -> str: ...

    @property
    def order(self) -> int:
        """2: outputs are desired accelerations; 1: desired velocities."""
        ...

    @property
    def has_estimator(self) -> bool:
        """Its state is mu_hat (E,), the estimates of the mismatches."""
        ...

    @property
    def has_motion(self) -> bool:
        """Motion parameters (``params``, ``A_v`` (n, E)) steer the formation."""
        ...

    @property
    def formation(self) -> Formation: ...

    @property
    def state_size(self) -> int: ...

    def initial_state(self) -> FloatArray: ...

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(output (n, m), ds/dt (state_size,)) at positions p, velocities v, state s."""
        ...

    def lyapunov(self, p: FloatArray, v: FloatArray, s: FloatArray) -> float:
        """The paper's Lyapunov function for this law, NaN where it gives none."""
        ...

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """``lyapunov`` at K samples at once: p, v (K, n, m), s (K, state_size) -> (K,)."""
        ...

    def mu_hat(self, s: FloatArray) -> FloatArray | None:
        """The estimates of the mismatches (E,), None for laws without an estimator."""
        ...


@runtime_checkable
class PerAgentLaw(Law, Protocol):
    """A law that can be evaluated from each agent's own view (an imperfect network)."""

    def rates_view(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(output (n, m), ds/dt) with agent i's rows computed from the rows of ``view`` it owns;
        equals ``rates(p, v, s)`` at ``perfect_view(p, v, graph)``."""
        ...


def supports_view(law: Law) -> bool:
    """Whether ``law.rates_view`` is the per-agent form of its ``rates``: it has one, and no class
    below the one defining ``rates_view`` overrides ``rates`` (a subclass that changes ``rates``
    only would otherwise run a different law on an imperfect network)."""
    if not isinstance(law, PerAgentLaw):
        return False
    mro = type(law).__mro__
    owner_view = next(c for c in mro if "rates_view" in c.__dict__)
    owner_rates = next(c for c in mro if "rates" in c.__dict__)
    return issubclass(owner_view, owner_rates)


class _Measured(NamedTuple):
    """Each end's measurement of every edge and its own error: z (E, m), e (E,), seen_tail (E,) or None."""

    z_t: FloatArray
    z_h: FloatArray
    e_t: FloatArray
    e_h: FloatArray
    seen_t: FloatArray | None


@dataclass(frozen=True, eq=False)
class _EdgeLaw:
    """Constant data shared by the laws: index products built once from the formation."""

    formation: Formation
    c1: float = 1.0
    c2: float = 1.0
    range_bias: FloatArray | None = None  # (n,) m: agent i measures every distance as ||z|| + b_i
    _Bt: FloatArray | scipy.sparse.csr_array = field(init=False, repr=False)
    _S1: FloatArray | scipy.sparse.csr_array = field(init=False, repr=False)
    _S2: FloatArray | scipy.sparse.csr_array = field(init=False, repr=False)
    _d2_head: FloatArray = field(init=False, repr=False)
    _mu: FloatArray = field(init=False, repr=False)
    _mismatched: bool = field(init=False, repr=False, default=False)  # any mu_k != 0 (asked at every sample)

    def __post_init__(self) -> None:
        g = self.formation.graph
        object.__setattr__(self, "_Bt", _matrix_op(g.B.T))
        object.__setattr__(self, "_S1", _matrix_op(g.S1))
        object.__setattr__(self, "_S2", _matrix_op(g.S2))
        object.__setattr__(self, "_d2_head", self.formation.d2_head)
        object.__setattr__(self, "_mu", self.formation.mismatch.copy())
        object.__setattr__(self, "_mismatched", bool(np.any(self._mu != 0)))
        if self.range_bias is not None:
            b = np.array(self.range_bias, dtype=np.float64)
            if b.shape != (g.n,):
                raise ValueError(f"range_bias needs one value per agent ({g.n}), got shape {b.shape}")
            object.__setattr__(self, "range_bias", b)

    @property
    def state_size(self) -> int:
        return 0

    def initial_state(self) -> FloatArray:
        return np.zeros(self.state_size)

    def mu_hat(self, s: FloatArray) -> FloatArray | None:
        return None

    def _edges(self, p: FloatArray) -> tuple[FloatArray, FloatArray]:
        """True z (E, m) and the heads' errors e (E,) against d_k² (the paper's e)."""
        z = self._Bt @ p
        return z, np.einsum("ij,ij->i", z, z) - self._d2_head

    def _measure(self, p: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """What each end of every edge measures: (z at the tail, z at the head, the tail's own
        error ||z||² - (d_k² - mu_k) = e_k + mu_k, the head's own error e_k), shapes (E, m) and (E,).

        With a range bias each agent sees every distance longer by its b_i, along the true direction.
        """
        z, e = self._edges(p)
        if self.range_bias is None:
            return z, z, e + self._mu, e
        g = self.formation.graph
        r = np.sqrt(np.einsum("ij,ij->i", z, z))
        bt, bh = self.range_bias[g.tails], self.range_bias[g.heads]
        scale_t = 1.0 + bt / np.maximum(r, 1e-300)
        scale_h = 1.0 + bh / np.maximum(r, 1e-300)
        d2_tail = self._d2_head - self._mu
        return z * scale_t[:, None], z * scale_h[:, None], (r + bt) ** 2 - d2_tail, (r + bh) ** 2 - self._d2_head

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        raise NotImplementedError

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(output (n, m), ds/dt) from the true state: the law on a perfect network."""
        return self._output(_Measured(*self._measure(p), None), v, s)

    def rates_view(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(output (n, m), ds/dt) from each agent's view: its own errors from the z it measured,
        ||z||² - (d_k² - mu_k) at the tail and ||z||² - d_k² at the head, zero on a lost edge."""
        zt, zh = view.z_tail, view.z_head
        e_t = (np.einsum("ij,ij->i", zt, zt) - self._d2_head + self._mu) * view.seen_tail
        e_h = (np.einsum("ij,ij->i", zh, zh) - self._d2_head) * view.seen_head
        return self._output(_Measured(zt, zh, e_t, e_h, view.seen_tail), view.v, s)

    def _shape_term(self, z_t: FloatArray, z_h: FloatArray, e_t: FloatArray, e_h: FloatArray) -> FloatArray:
        """Σ_k b_ik z_k e_k^(i) (n, m) with each agent's own measurement and error."""
        out: FloatArray = self._S1 @ (z_t * e_t[:, None]) + self._S2 @ (z_h * e_h[:, None])
        return out

    def lyapunov(self, p: FloatArray, v: FloatArray, s: FloatArray) -> float:
        """The paper's Lyapunov function at one state, NaN where it gives none (``lyapunov_samples``)."""
        return float(self.lyapunov_samples(p[None], v[None], s[None])[0])

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        raise NotImplementedError

    def _edges_samples(self, p: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``_edges`` at K samples: p (K, n, m) -> z (K, E, m), e (K, E)."""
        z = relative_positions(p, self.formation.graph)
        return z, squared_errors(z, self._d2_head)

    def _energy(self, v: FloatArray, e: FloatArray) -> FloatArray:
        """½||v||² + c2/4 ||e||² per sample: v (K, n, m), e (K, E) -> (K,)."""
        out: FloatArray = 0.5 * np.einsum("kij,kij->k", v, v) + 0.25 * self.c2 * np.einsum("ki,ki->k", e, e)
        return out

    def _no_function(self, p: FloatArray) -> FloatArray:
        return np.full(p.shape[0], np.nan)


@dataclass(frozen=True, eq=False)
class GradientLaw(_EdgeLaw):
    """eq. (un) with gains, u = -c1 v - c2 B̄ D_z e; with mismatches eq. (umu)."""

    name: str = "gradient"
    order: int = 2
    has_estimator: bool = False
    has_motion: bool = False

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        return -self.c1 * v - self.c2 * self._shape_term(m.z_t, m.z_h, m.e_t, m.e_h), s[:0]

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """φ = ½||v||² + c2/4 ||e||² (eq. phi); no Lyapunov function with mismatches."""
        if self._mismatched:
            return self._no_function(p)
        _, e = self._edges_samples(p)
        return self._energy(v, e)


@dataclass(frozen=True, eq=False)
class _EstimatorLaw(_EdgeLaw):
    """The laws whose state is mu_hat (E,): the tails' estimates of the mismatches."""

    mu_hat0: FloatArray | None = None

    @property
    def state_size(self) -> int:
        return self.formation.graph.num_edges

    def initial_state(self) -> FloatArray:
        if self.mu_hat0 is None:
            return np.zeros(self.state_size)
        return np.array(self.mu_hat0, dtype=np.float64)

    def mu_hat(self, s: FloatArray) -> FloatArray | None:
        return s

    def _accel(self, m: _Measured, v: FloatArray, s: FloatArray) -> FloatArray:
        """u = -c1 v - c2 (B̄ D_z e + S̄1 D_z (mu - mu_hat)), with the tails' z and own errors."""
        e_t = m.e_t - s if m.seen_t is None else m.e_t - s * m.seen_t
        out: FloatArray = -self.c1 * v - self.c2 * self._shape_term(m.z_t, m.z_h, e_t, m.e_h)
        return out


@dataclass(frozen=True, eq=False)
class VelocityEstimatorLaw(_EstimatorLaw):
    """Theorem est: u = -c1 v - c2 (B̄ D_z e + S̄1 D_z (mu - mu_hat)), d mu_hat/dt = -D_zᵀ S̄1ᵀ v.

    The tail of edge k estimates mu_k from z_k and its own velocity (sign as docs/paper.md, slip 1).
    ``sign`` = +1 gives the proof's printed eq. (Vest), which diverges; kept to show the slip.
    """

    sign: float = -1.0
    name: str = "estimator-velocity"
    order: int = 2
    has_estimator: bool = True
    has_motion: bool = False

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        v_tail = self._S1.T @ v  # (E, m): each edge's tail velocity
        return self._accel(m, v, s), self.sign * np.einsum("ij,ij->i", m.z_t, v_tail)

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """V = ½||v||² + c2/4 ||e||² + c2/2 ||mu - mu_hat||², with dV/dt = -c1 ||v||²."""
        _, e = self._edges_samples(p)
        xi = self._mu - s
        out: FloatArray = self._energy(v, e) + 0.5 * self.c2 * np.einsum("ki,ki->k", xi, xi)
        return out


@dataclass(frozen=True, eq=False)
class GainEstimatorLaw(_EstimatorLaw):
    """Theorem est2: the same u, with d mu_hat_k/dt = kappa (e_k + mu_k - mu_hat_k).

    The tail measures its own error e_k + mu_k, so the estimator is distributed.
    """

    kappa: float = 1.0
    name: str = "estimator-gain"
    order: int = 2
    has_estimator: bool = True
    has_motion: bool = False
    _P: FloatArray | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        super().__post_init__()
        f = self.formation
        size = f.n * f.dimension + f.graph.num_edges
        P = None
        if size <= 400:  # P solves a dense Lyapunov equation: only for small formations
            # Hurwitz with the same margin as check_assumption1: an eigenvalue at 0 up to rounding
            # (the printed hexagon) must not count, or P is the ill-posed solution of a singular equation
            if check_assumption1(f.shape, f.graph, self.c1, self.c2).hurwitz:
                F = assumption1_matrix(f.shape, f.graph, self.c1, self.c2)
                P = scipy.linalg.solve_continuous_lyapunov(F.T, -2.0 * np.eye(size))
        object.__setattr__(self, "_P", P)

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        ds = self.kappa * (m.e_t - s)
        return self._accel(m, v, s), ds if m.seen_t is None else ds * m.seen_t  # a lost edge holds its estimate

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """eq. (Vh2): [v; e]ᵀ P [v; e] + ½||h||², h = e + mu - mu_hat, Fᵀ P + P F = -2I.

        A local Lyapunov function (from the linearisation): NaN without Assumption 1 or for
        formations too large to solve for P. P is solved at z* in the shape's own frame, and the
        equilibrium set holds every rotation of z* (F at Q z* is F conjugated by Q̄), so v enters
        in the frame that best aligns the formation with the shape (orthogonal Procrustes): V
        does not depend on the world frame.
        """
        if self._P is None:
            return self._no_function(p)
        _, e = self._edges_samples(p)
        shape = self.formation.shape
        U, _, Vt = np.linalg.svd(np.einsum("kni,nj->kij", p - p.mean(axis=1, keepdims=True),
                                           shape - shape.mean(axis=0)))
        v_body = v @ (U @ Vt)  # p_i - p_c ≈ Q (p*_i - p*_c) with Q = U Vt, v_body_i = Qᵀ v_i
        x = np.concatenate([v_body.reshape(p.shape[0], -1), e], axis=1)
        h = e + self._mu - s
        out: FloatArray = np.einsum("ki,ij,kj->k", x, self._P, x) + 0.5 * np.einsum("ki,ki->k", h, h)
        return out


AccelerationTerm = Literal["distributed", "full"]


@dataclass(frozen=True, eq=False)
class MotionLaw(_EdgeLaw):
    """Theorem rec: u = -c1 v - c2 B̄ D_z e + Ā z, A = c1 A_v + A_a.

    ``acceleration_term`` "distributed" (default) replaces A_a by an equivalent matrix on each
    agent's own edges (docs/paper.md, slip 4); "full" uses A_a = A_v Bᵀ A_v as printed.
    """

    params: MotionParameters = field(default_factory=lambda: MotionParameters(np.zeros(0), np.zeros(0)))
    acceleration_term: AccelerationTerm = "distributed"
    name: str = "motion"
    order: int = 2
    has_estimator: bool = False
    has_motion: bool = True
    A_v: FloatArray = field(init=False, repr=False)
    A_a: FloatArray = field(init=False, repr=False)
    A: FloatArray = field(init=False, repr=False)
    exact_distributed: bool = field(init=False, repr=False, default=True)
    _A_parts: MotionParts = field(init=False, repr=False)
    _A_view: MotionParts = field(init=False, repr=False)  # split by who measures, for views

    def _motion(self, m: _Measured) -> FloatArray:
        return motion_term(self._A_parts if m.seen_t is None else self._A_view, m.z_t, m.z_h)
    _Av_op: FloatArray | scipy.sparse.csr_array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        g = self.formation.graph
        A_v = velocity_matrix(g, self.params)
        A_a = acceleration_matrix(g, A_v)
        exact = True
        if self.acceleration_term == "distributed":
            A_a, exact = distributed_acceleration_matrix(g, A_a, self.formation.shape)
        object.__setattr__(self, "A_v", A_v)
        object.__setattr__(self, "A_a", A_a)
        object.__setattr__(self, "exact_distributed", exact)
        A = control_matrix(A_v, A_a, self.c1)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "_A_parts", motion_parts(g, A, self.range_bias is not None))
        object.__setattr__(self, "_A_view", motion_parts(g, A, True, strict=False))
        object.__setattr__(self, "_Av_op", _matrix_op(A_v))

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        u = -self.c1 * v - self.c2 * self._shape_term(m.z_t, m.z_h, m.e_t, m.e_h) + self._motion(m)
        return u, s[:0]

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """eq. (Vmot) with epsilon = 0: c2/4 ||e||² + ½||e_v||², e_v = v - Ā_v z."""
        z, e = self._edges_samples(p)
        return self._energy(v - per_sample(self._Av_op, z), e)


@dataclass(frozen=True, eq=False)
class FirstOrderGradientLaw(_EdgeLaw):
    """Single-integrator gradient law: desired velocity v = -c2 B̄ D_z e (own errors as above)."""

    name: str = "first-order-gradient"
    order: int = 1
    has_estimator: bool = False
    has_motion: bool = False

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        return -self.c2 * self._shape_term(m.z_t, m.z_h, m.e_t, m.e_h), s[:0]

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """c2/4 ||e||²; no Lyapunov function with mismatches."""
        if self._mismatched:
            return self._no_function(p)
        _, e = self._edges_samples(p)
        out: FloatArray = 0.25 * self.c2 * np.einsum("ki,ki->k", e, e)
        return out


@dataclass(frozen=True, eq=False)
class FirstOrderMotionLaw(_EdgeLaw):
    """Single-integrator motion law of [MaJaCa15]: v = -c2 B̄ D_z e + Ā_v z."""

    params: MotionParameters = field(default_factory=lambda: MotionParameters(np.zeros(0), np.zeros(0)))
    name: str = "first-order-motion"
    order: int = 1
    has_estimator: bool = False
    has_motion: bool = True
    A_v: FloatArray = field(init=False, repr=False)
    _A_parts: MotionParts = field(init=False, repr=False)
    _A_view: MotionParts = field(init=False, repr=False)  # split by who measures, for views

    def _motion(self, m: _Measured) -> FloatArray:
        return motion_term(self._A_parts if m.seen_t is None else self._A_view, m.z_t, m.z_h)

    def __post_init__(self) -> None:
        super().__post_init__()
        A_v = velocity_matrix(self.formation.graph, self.params)
        object.__setattr__(self, "A_v", A_v)
        object.__setattr__(self, "_A_parts", motion_parts(self.formation.graph, A_v, self.range_bias is not None))
        object.__setattr__(self, "_A_view", motion_parts(self.formation.graph, A_v, True, strict=False))

    def _output(self, m: _Measured, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        return -self.c2 * self._shape_term(m.z_t, m.z_h, m.e_t, m.e_h) + self._motion(m), s[:0]

    def lyapunov_samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        """c2/4 ||e||² (the shape part: the motion term has no energy of its own)."""
        _, e = self._edges_samples(p)
        out: FloatArray = 0.25 * self.c2 * np.einsum("ki,ki->k", e, e)
        return out

