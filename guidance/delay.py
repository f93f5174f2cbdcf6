"""Delay margins: the largest uniform sensing latency for which a law's linearisation stays stable.

Model of the delay: what an agent learns about its neighbours (relative positions, and so every
error and motion term built from them) is tau seconds old; its own velocity and its own estimator
state are current. Linearised at the desired shape the closed loop is the retarded system

    x'(t) = A0 x(t) + A1 x(t - tau),   x = (p (n·m), v (n·m), mu_hat (E)) row-major over agents,

with A1 acting only from the positions. Its characteristic function is
det(s I - A0 - A1 e^{-s tau}). The margin is the smallest tau > 0 at which a root reaches the
imaginary axis at s = i w, w > 0; roots at s = 0 (translations and rotations of the formation,
where det(A0 + A1) = 0) sit there for every tau and are not destabilised by it.

Second-order gradient law, x = (p, v): each eigenvalue lambda of L = 2 Rᵀ R (R the rigidity
matrix at the desired shape) gives s² + c1 s + c2 lambda e^{-s tau} = 0. With k = c2 lambda > 0
the crossing frequency solves w⁴ + c1² w² = k² and the phase gives
tau(k) = atan(c1 / w) / w, which decreases with k: the margin is tau(c2 lambda_max).
First-order gradient law, p' = -c2 L p(t - tau): tau = pi / (2 c2 lambda_max).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.sparse
import scipy.sparse.linalg

from guidance.graph import FloatArray, Graph, relative_positions
from guidance.rigidity import rigidity_matrix, trivial_motions

# The crossing search solves one N-square generalised eigenproblem per frequency sample.
CROSSING_MAX_SIZE = 80
_SAMPLES = 400


@dataclass(frozen=True)
class DelayMargin:
    """A predicted delay margin.

    ``margin`` s (inf: no crossing, stable for every latency; 0: unstable without delay),
    ``frequency`` rad/s of the crossing (NaN without one), ``method`` "closed-form" or "crossing",
    ``zero_modes`` the roots at s = 0 (rigid-body modes), ``exact`` False where the linearisation
    is an approximation of the law's (``note`` says why). NaN margin: not computed (``note``).
    """

    margin: float
    frequency: float
    method: str
    zero_modes: int
    exact: bool = True
    note: str = ""


@dataclass(frozen=True)
class DelayedLinearisation:
    """x' = A0 x + A1 x(t - tau), both (N, N), x = (p, v[, mu_hat]) or p for first-order laws."""

    A0: FloatArray
    A1: FloatArray


def gradient_laplacian(shape: FloatArray, graph: Graph) -> FloatArray:
    """L = 2 Rᵀ R (n·m, n·m) at the desired shape: the Jacobian of B̄ D_z e in p."""
    R = rigidity_matrix(shape, graph)
    out: FloatArray = 2.0 * R.T @ R
    return out


def largest_gradient_eigenvalue(shape: FloatArray, graph: Graph) -> float:
    """lambda_max of 2 Rᵀ R = the largest eigenvalue of 2 R Rᵀ (E, E); sparse for large graphs."""
    R = rigidity_matrix(shape, graph)
    if R.size <= 250_000:
        return float(np.linalg.eigvalsh(2.0 * R @ R.T)[-1])
    Rs = scipy.sparse.csr_array(R)
    K = 2.0 * (Rs @ Rs.T)
    # a fixed start vector: ARPACK's default is random, which moves the last digits from run to run
    v0 = np.linspace(1.0, 2.0, K.shape[0])
    val = scipy.sparse.linalg.eigsh(K, k=1, which="LA", v0=v0, return_eigenvectors=False)
    return float(val[0])


def second_order_mode_margin(c1: float, k: float) -> tuple[float, float]:
    """(tau, w) for s² + c1 s + k e^{-s tau} = 0, k > 0: the first crossing of the imaginary axis."""
    w = float(np.sqrt(0.5 * (np.sqrt(c1**4 + 4.0 * k * k) - c1 * c1)))
    return float(np.arctan2(c1, w) / w), w


def gradient_delay_margin(shape: FloatArray, graph: Graph, c1: float, c2: float, *, order: int = 2) -> DelayMargin:
    """Closed form for the gradient laws (second order: u = -c1 v - c2 B̄ D_z e; first: v = -c2 B̄ D_z e)."""
    lam = largest_gradient_eigenvalue(shape, graph)
    n, m = shape.shape
    zero = trivial_motions(n, m)
    if lam <= 0:  # no edge: nothing couples the agents
        return DelayMargin(float("inf"), float("nan"), "closed-form", n * m)
    if order == 1:
        k = c2 * lam
        return DelayMargin(float(np.pi / (2.0 * k)), k, "closed-form", zero)
    tau, w = second_order_mode_margin(c1, c2 * lam)
    return DelayMargin(tau, w, "closed-form", zero)


def tail_coupling(shape: FloatArray, graph: Graph) -> FloatArray:
    """W (n·m, E): column k holds z*_k at the tail's block, the Jacobian of S̄1 D_z x in x."""
    n, m = shape.shape
    E = graph.num_edges
    z = relative_positions(shape, graph)
    W = np.zeros((n, m, E))
    W[graph.tails, :, np.arange(E)] = z
    return W.reshape(n * m, E)


def delayed_linearisation(shape: FloatArray, graph: Graph, c1: float, c2: float, *, order: int = 2,
                          motion: FloatArray | None = None, estimator: str | None = None,
                          estimator_sign: float = -1.0, kappa: float = 1.0) -> DelayedLinearisation:
    """(A0, A1) of a law at the desired shape (estimates at the mismatches).

    ``motion`` (n, E): the law's motion matrix (A = c1 A_v + A_a for second order, A_v for first),
    whose term A z reads delayed relative positions. ``estimator`` "velocity" (d mu_hat/dt =
    sign D_zᵀ S̄1ᵀ v, the tail's own velocity: undelayed) or "gain" (d mu_hat/dt = kappa
    (e + mu - mu_hat), the tail's measured error: delayed).
    """
    n, m = shape.shape
    nm = n * m
    E = graph.num_edges
    K = -c2 * gradient_laplacian(shape, graph)
    if motion is not None:
        K = K + np.kron(motion @ graph.B.T, np.eye(m))
    if order == 1:
        if estimator is not None:
            raise ValueError("first-order laws have no estimator here")
        return DelayedLinearisation(np.zeros((nm, nm)), K)
    size = 2 * nm + (E if estimator is not None else 0)
    A0 = np.zeros((size, size))
    A1 = np.zeros((size, size))
    A0[:nm, nm:2 * nm] = np.eye(nm)
    A0[nm:2 * nm, nm:2 * nm] = -c1 * np.eye(nm)
    A1[nm:2 * nm, :nm] = K
    if estimator is not None:
        W = tail_coupling(shape, graph)
        A0[nm:2 * nm, 2 * nm:] = c2 * W  # the tails' term z_k (e_k + mu_k - mu_hat_k) in u
        if estimator == "velocity":
            A0[2 * nm:, nm:2 * nm] = estimator_sign * W.T
        elif estimator == "gain":
            A1[2 * nm:, :nm] = 2.0 * kappa * rigidity_matrix(shape, graph)
            A0[2 * nm:, 2 * nm:] = -kappa * np.eye(E)
        else:
            raise ValueError(f"estimator is 'velocity' or 'gain', got {estimator!r}")
    return DelayedLinearisation(A0, A1)


def _finite_z(A0: FloatArray, A1: FloatArray, w: float) -> tuple[FloatArray, FloatArray]:
    """(alpha, beta) of the finite z = alpha / beta with det(i w I - A0 - z A1) = 0."""
    N = A0.shape[0]
    alpha, beta = scipy.linalg.eigvals(1j * w * np.eye(N) - A0, A1.astype(complex), homogeneous_eigvals=True)
    keep = np.abs(beta) > 1e-12 * np.maximum(np.abs(alpha), 1.0)  # A1 is singular: infinite z dropped
    return alpha[keep], beta[keep]


def _log_unit_distance(A0: FloatArray, A1: FloatArray, w: float) -> FloatArray:
    """log|z| of the finite z at frequency w."""
    alpha, beta = _finite_z(A0, A1, w)
    out: FloatArray = np.log(np.abs(alpha)) - np.log(np.abs(beta))
    return out


def _closest(A0: FloatArray, A1: FloatArray, w: float) -> tuple[float, complex]:
    """(min |log|z||, that z) at frequency w."""
    alpha, beta = _finite_z(A0, A1, w)
    if alpha.size == 0:
        return float("inf"), complex("nan")
    z = alpha / beta
    d = np.abs(np.log(np.abs(z)))
    j = int(np.argmin(d))
    return float(d[j]), complex(z[j])


def _inside(A0: FloatArray, A1: FloatArray, w: float) -> int:
    return int(np.sum(_log_unit_distance(A0, A1, w) < 0))


def crossing_frequencies(lin: DelayedLinearisation, *, samples: int = _SAMPLES) -> list[tuple[float, float]]:
    """Every (w, tau) with w > 0 where det(i w I - A0 - A1 e^{-i w tau}) = 0, tau the smallest ≥ 0.

    At a crossing some z = e^{-i w tau} of the pencil (i w I - A0, A1) lies on the unit circle.
    The frequencies are bounded by ||A0|| + ||A1|| (i w is then an eigenvalue of A0 + z A1);
    on a logarithmic grid below that bound, a change in the number of z inside the circle is
    bisected to rounding, and a near-touch (a local minimum of min |log|z||) is polished with Brent.
    """
    A0, A1 = lin.A0, lin.A1
    w_max = float(np.linalg.norm(A0, 2) + np.linalg.norm(A1, 2))
    if w_max == 0:
        return []
    grid = np.geomspace(1e-6 * w_max, w_max * 1.01, samples)
    logs = [_log_unit_distance(A0, A1, w) for w in grid]
    counts = np.array([int(np.sum(x < 0)) for x in logs])
    dist = np.array([float(np.abs(x).min()) if x.size else np.inf for x in logs])
    found: list[float] = []
    for j in range(samples - 1):
        lo, hi = float(grid[j]), float(grid[j + 1])
        if counts[j] != counts[j + 1]:
            c_lo = counts[j]
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if _inside(A0, A1, mid) == c_lo:
                    lo = mid
                else:
                    hi = mid
                if hi - lo <= 1e-11 * hi:
                    break
            found.append(0.5 * (lo + hi))
        elif 0 < j and dist[j] < 1e-2 and dist[j] <= dist[j - 1] and dist[j] <= dist[j + 1]:
            res = scipy.optimize.minimize_scalar(lambda w: _closest(A0, A1, w)[0], bounds=(grid[j - 1], hi),
                                                 method="bounded", options={"xatol": 1e-13 * hi})
            if res.fun < 1e-7:
                found.append(float(res.x))
    out = []
    for w in found:
        _, z = _closest(A0, A1, w)
        tau = float(np.mod(-np.angle(z), 2 * np.pi) / w)
        out.append((w, tau))
    return out


def general_delay_margin(lin: DelayedLinearisation, *, zero_tol: float = 1e-7, exact: bool = True,
                         note: str = "") -> DelayMargin:
    """The margin of x' = A0 x + A1 x(t - tau) by the crossing search (N ≤ CROSSING_MAX_SIZE)."""
    N = lin.A0.shape[0]
    if N > CROSSING_MAX_SIZE:
        raise ValueError(f"the crossing search handles up to {CROSSING_MAX_SIZE} states, got {N}")
    key = (lin.A0.tobytes(), lin.A1.tobytes(), N, zero_tol, exact, note)
    if key not in _CACHE:  # sweeps assemble the same linearisation once per run
        if len(_CACHE) >= 64:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = _general(lin, zero_tol, exact, note)
    return _CACHE[key]


_CACHE: dict[tuple[bytes, bytes, int, float, bool, str], DelayMargin] = {}


def _general(lin: DelayedLinearisation, zero_tol: float, exact: bool, note: str) -> DelayMargin:
    lam = np.linalg.eigvals(lin.A0 + lin.A1)
    scale = max(1.0, float(np.abs(lam).max()))
    zero = np.abs(lam) < zero_tol * scale
    if np.any(lam.real[~zero] >= 0):
        return DelayMargin(0.0, float("nan"), "crossing", int(zero.sum()), exact,
                           "; ".join(x for x in (note, "the linearisation is unstable without delay") if x))
    crossings = crossing_frequencies(lin)
    if not crossings:
        return DelayMargin(float("inf"), float("nan"), "crossing", int(zero.sum()), exact, note)
    w, tau = min(crossings, key=lambda c: c[1])
    return DelayMargin(tau, w, "crossing", int(zero.sum()), exact, note)


def delay_margin(shape: FloatArray, graph: Graph, c1: float = 1.0, c2: float = 1.0, *, order: int = 2,
                 motion: FloatArray | None = None, estimator: str | None = None, estimator_sign: float = -1.0,
                 kappa: float = 1.0, exact: bool = True, note: str = "") -> DelayMargin:
    """The delay margin (s) of a law on the framework (shape (n, m) desired positions, graph).

    The gradient laws (no ``motion``, no ``estimator``) use the closed form (any size); the
    others the crossing search on :func:`delayed_linearisation` (see its arguments), for up to
    CROSSING_MAX_SIZE states: beyond, the margin is NaN and ``note`` says so.
    """
    if motion is None and estimator is None:
        out = gradient_delay_margin(shape, graph, c1, c2, order=order)
        return DelayMargin(out.margin, out.frequency, out.method, out.zero_modes, exact, note)
    lin = delayed_linearisation(shape, graph, c1, c2, order=order, motion=motion, estimator=estimator,
                                estimator_sign=estimator_sign, kappa=kappa)
    if lin.A0.shape[0] > CROSSING_MAX_SIZE:
        why = f"{lin.A0.shape[0]} states: beyond the crossing search's {CROSSING_MAX_SIZE}"
        return DelayMargin(float("nan"), float("nan"), "crossing", 0, exact, "; ".join(x for x in (note, why) if x))
    return general_delay_margin(lin, exact=exact, note=note)
