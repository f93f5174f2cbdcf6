"""Slow reference implementations, written straight from the paper's formulas (tests only).

Everything here works on plain arrays and the paper's stacked vectors: p = col(p_1, ..., p_n)
(n·m,), z = B̄ᵀ p (E·m,), B̄ = B ⊗ I_m built densely with np.kron, D_z the block-diagonal
(E·m, E) matrix built edge by edge. Nothing here imports guidance, so a test that compares the
package with these functions compares two independent implementations. Agents and edges are
0-based; the incidence convention is the paper's: b_ik = +1 at the tail, -1 at the head.

Also two integrators used by the tests: a fixed-step RK4 and a DOP853 wrapper.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

Array = NDArray[np.float64]


# --- graphs ---------------------------------------------------------------------------------------


def incidence(n: int, edges: Sequence[tuple[int, int]]) -> Array:
    """B (n, E) from (tail, head) pairs, one edge at a time."""
    B = np.zeros((n, len(edges)))
    for k, (tail, head) in enumerate(edges):
        B[tail, k] = 1.0
        B[head, k] = -1.0
    return B


def split_incidence(B: Array) -> tuple[Array, Array]:
    """(S1, S2): S1 is B with its -1 entries set to 0, S2 = B - S1 (the paper's definition)."""
    S1 = np.zeros_like(B)
    for i in range(B.shape[0]):
        for k in range(B.shape[1]):
            if B[i, k] == 1.0:
                S1[i, k] = 1.0
    return S1, B - S1


def bar(A: Array, m: int) -> Array:
    """Ā = A ⊗ I_m."""
    return np.asarray(np.kron(A, np.eye(m)), dtype=np.float64)


def stacked(x: Array) -> Array:
    """col(x_1, ..., x_k) of the rows of x (k, m)."""
    return np.asarray(x, dtype=np.float64).reshape(-1)


def D(x: Array, m: int) -> Array:
    """D_x = diag{x_k} (k·m, k) for a stacked vector x of k blocks of size m, block by block."""
    k = x.size // m
    out = np.zeros((k * m, k))
    for j in range(k):
        out[j * m : (j + 1) * m, j] = x[j * m : (j + 1) * m]
    return out


def z_of(B: Array, p: Array) -> Array:
    """z = B̄ᵀ p (E·m,) for positions p (n, m)."""
    m = p.shape[1]
    return bar(B, m).T @ stacked(p)


def errors(z: Array, d2: Array, m: int) -> Array:
    """e_k = ||z_k||² - d_k², edge by edge."""
    E = z.size // m
    e = np.zeros(E)
    for k in range(E):
        zk = z[k * m : (k + 1) * m]
        e[k] = float(zk @ zk) - d2[k]
    return e


def squared_distances(B: Array, p: Array) -> Array:
    """||z_k||² (E,) of positions p (n, m): the heads' d_k² when p is the desired shape."""
    return errors(z_of(B, p), np.zeros(B.shape[1]), p.shape[1])


def edge_function(edges: Sequence[tuple[int, int]], p_flat: Array, m: int) -> Array:
    """f_G(p) = col_k(||z_k||²) for stacked positions p_flat (n·m,)."""
    p = p_flat.reshape(-1, m)
    return np.array([float((p[t] - p[h]) @ (p[t] - p[h])) for t, h in edges])


def rigidity_matrix(B: Array, p: Array) -> Array:
    """R(z) = D_zᵀ B̄ᵀ (E, n·m)."""
    m = p.shape[1]
    return D(z_of(B, p), m).T @ bar(B, m).T


# --- laws (the paper's formulas, with the gains c1, c2) ----------------------------------------


def shape_terms(B: Array, p: Array, d2: Array) -> tuple[Array, Array, Array, Array, int]:
    """(B̄, S̄1, D_z, e, m) at positions p."""
    m = p.shape[1]
    S1, _ = split_incidence(B)
    z = z_of(B, p)
    return bar(B, m), bar(S1, m), D(z, m), errors(z, d2, m), m


def gradient_u(B: Array, p: Array, v: Array, d2: Array, mu: Array, c1: float, c2: float) -> Array:
    """eq. (umu) with gains: u = -c1 v - c2 B̄ D_z e - c2 S̄1 D_z mu (n, m)."""
    Bb, S1b, Dz, e, m = shape_terms(B, p, d2)
    u = -c1 * stacked(v) - c2 * Bb @ (Dz @ e) - c2 * S1b @ (Dz @ mu)
    return u.reshape(-1, m)


def velocity_estimator(
    B: Array, p: Array, v: Array, mu_hat: Array, d2: Array, mu: Array, c1: float, c2: float
) -> tuple[Array, Array]:
    """Theorem est: u = -c1 v - c2 B̄ D_z e - c2 S̄1 D_z (mu - mu_hat), d mu_hat/dt = -D_zᵀ S̄1ᵀ v."""
    Bb, S1b, Dz, e, m = shape_terms(B, p, d2)
    u = -c1 * stacked(v) - c2 * Bb @ (Dz @ e) - c2 * S1b @ (Dz @ (mu - mu_hat))
    rate = -Dz.T @ (S1b.T @ stacked(v))
    return u.reshape(-1, m), rate


def gain_estimator(
    B: Array, p: Array, v: Array, mu_hat: Array, d2: Array, mu: Array, c1: float, c2: float, kappa: float
) -> tuple[Array, Array]:
    """Theorem est2: the same u, d mu_hat_k/dt = kappa (e_k + mu_k - mu_hat_k) (eq. uk)."""
    Bb, S1b, Dz, e, m = shape_terms(B, p, d2)
    u = -c1 * stacked(v) - c2 * Bb @ (Dz @ e) - c2 * S1b @ (Dz @ (mu - mu_hat))
    rate = np.array([kappa * (e[k] + mu[k] - mu_hat[k]) for k in range(e.size)])
    return u.reshape(-1, m), rate


def motion_matrix(B: Array, mu: Array, mu_tilde: Array) -> Array:
    """A(mu, mu_tilde) of eq. (A): a_ik = mu_k at the tail, mu_tilde_k at the head."""
    A = np.zeros_like(B)
    for i in range(B.shape[0]):
        for k in range(B.shape[1]):
            if B[i, k] == 1.0:
                A[i, k] = mu[k]
            elif B[i, k] == -1.0:
                A[i, k] = mu_tilde[k]
    return A


def acceleration_matrix(B: Array, A_v: Array) -> Array:
    """A_a = A_v Bᵀ A_v, from v*' = Ā_v B̄ᵀ v* = Ā_v B̄ᵀ Ā_v z*."""
    return A_v @ B.T @ A_v


def distributed_acceleration_matrix(B: Array, A_a: Array, z_star: Array) -> tuple[Array, bool]:
    """An A_s supported on each agent's own edges replacing A_a (docs/paper.md, slip 4), in closed form.

    Exact means A_s Bᵀ = A_a Bᵀ =: M. Row i of A_s Bᵀ is Σ_{k = (i, j)} c_k (b_ik e_i + b_jk e_j)ᵀ,
    so M[i, l] must vanish for every agent l not adjacent to i, and then c_k = M[i, j] / b_jk (the
    diagonal M[i, i] = -Σ_j M[i, j] holds by itself since M 1 = A_a Bᵀ 1 = 0). If that fails for
    some agent, each row is instead the least-norm solution of Σ_{k own} a_ik z*_k = (A_a z*)_i
    (z_star (E, m)).
    """
    n, E = B.shape
    M = A_a @ B.T
    A_s = np.zeros((n, E))
    exact = True
    for i in range(n):
        neighbours = {}
        for k in range(E):
            if B[i, k] != 0:
                j = next(a for a in range(n) if a != i and B[a, k] != 0)
                neighbours[j] = k
        for l in range(n):
            if l != i and l not in neighbours and abs(M[i, l]) > 1e-9 * max(1.0, np.abs(A_a[i]).max()):
                exact = False
        for j, k in neighbours.items():
            A_s[i, k] = M[i, j] / B[j, k]
    if exact:
        return A_s, True
    target = A_a @ z_star
    A_s = np.zeros((n, E))
    for i in range(n):
        own = [k for k in range(E) if B[i, k] != 0]
        A_s[i, own] = np.linalg.pinv(z_star[own].T) @ target[i]
    return A_s, False


def motion_u(B: Array, p: Array, v: Array, d2: Array, mismatch: Array, A: Array, c1: float, c2: float) -> Array:
    """eq. (uA) plus mismatches: u = -c1 v - c2 B̄ D_z e - c2 S̄1 D_z mu + Ā z."""
    Bb, S1b, Dz, e, m = shape_terms(B, p, d2)
    z = z_of(B, p)
    u = -c1 * stacked(v) - c2 * Bb @ (Dz @ e) - c2 * S1b @ (Dz @ mismatch) + bar(A, m) @ z
    return u.reshape(-1, m)


def first_order_gradient_v(B: Array, p: Array, d2: Array, mu: Array, c2: float) -> Array:
    """Single integrator: p' = -c2 B̄ D_z e - c2 S̄1 D_z mu."""
    Bb, S1b, Dz, e, m = shape_terms(B, p, d2)
    return (-c2 * Bb @ (Dz @ e) - c2 * S1b @ (Dz @ mu)).reshape(-1, m)


def first_order_motion_v(B: Array, p: Array, d2: Array, mu: Array, A_v: Array, c2: float) -> Array:
    """Single integrator with motion parameters [MaJaCa15]: p' = -c2 B̄ D_z e - c2 S̄1 D_z mu + Ā_v z."""
    m = p.shape[1]
    return first_order_gradient_v(B, p, d2, mu, c2) + (bar(A_v, m) @ z_of(B, p)).reshape(-1, m)


# --- analysis --------------------------------------------------------------------------------------


def assumption1_F(B: Array, p_star: Array, c1: float = 1.0, c2: float = 1.0) -> Array:
    """F = [[-c1 Ī, -c2 S̄2 D_z*], [2 D_z*ᵀ B̄ᵀ, 0]] (Assumption 1 with gains)."""
    n, m = p_star.shape
    E = B.shape[1]
    _, S2 = split_incidence(B)
    Dz = D(z_of(B, p_star), m)
    top = np.hstack([-c1 * np.eye(n * m), -c2 * bar(S2, m) @ Dz])
    bottom = np.hstack([2 * Dz.T @ bar(B, m).T, np.zeros((E, E))])
    return np.vstack([top, bottom])


def rigid_fit(p: Array, v: Array) -> tuple[Array, Array, float]:
    """Least squares of v_i = v_c + ω × (p_i - p_c) as one stacked linear system: (v_c, ω, rms)."""
    n, m = p.shape
    r = p - p.mean(axis=0)
    rows = []
    for i in range(n):
        if m == 2:
            rows.append(np.hstack([np.eye(2), np.array([[-r[i, 1]], [r[i, 0]]])]))
        else:
            cross = np.array([[0.0, -r[i, 2], r[i, 1]], [r[i, 2], 0.0, -r[i, 0]], [-r[i, 1], r[i, 0], 0.0]])
            rows.append(np.hstack([np.eye(3), -cross]))  # ω × r = -[r]× ω
    M = np.vstack(rows)
    x, *_ = np.linalg.lstsq(M, stacked(v), rcond=None)
    rms = float(np.sqrt(np.sum((M @ x - stacked(v)) ** 2) / n))
    return x[:m], (x[m] if m == 2 else x[m:]), rms


# --- integrators ----------------------------------------------------------------------------------


def rk4(f: Callable[[Array], Array], x0: Array, dt: float, steps: int) -> Array:
    """Fixed-step classical RK4 of x' = f(x); returns the states (steps + 1, len(x0))."""
    xs = np.empty((steps + 1, x0.size))
    xs[0] = x = np.array(x0, dtype=np.float64)
    for j in range(steps):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs[j + 1] = x
    return xs


def dop853(
    f: Callable[[Array], Array], x0: Array, t_end: float, t_eval: Sequence[float] | None = None, tol: float = 1e-9
) -> Array:
    """solve_ivp DOP853 at rtol = atol = tol; the states (len(t_eval), len(x0)) (the final one without t_eval)."""
    sol = solve_ivp(lambda t, x: f(x), (0.0, t_end), x0, method="DOP853", rtol=tol, atol=tol, t_eval=t_eval)
    assert sol.success, sol.message
    return sol.y.T if t_eval is not None else sol.y[:, -1:].T


def closed_loop(law: object, n: int, m: int) -> Callable[[Array], Array]:
    """x' for x = [p, v, s] (second-order law: p' = v, v' = u) or x = [p, s] (first order: p' = u).

    ``law`` is anything with ``order`` and ``rates(p, v, s) -> (output, ds)``.
    """
    order = law.order  # type: ignore[attr-defined]
    rates = law.rates  # type: ignore[attr-defined]
    nm = n * m
    if order == 2:

        def f2(x: Array) -> Array:
            p, v, s = x[:nm].reshape(n, m), x[nm : 2 * nm].reshape(n, m), x[2 * nm :]
            u, ds = rates(p, v, s)
            return np.concatenate([x[nm : 2 * nm], u.ravel(), ds])

        return f2

    def f1(x: Array) -> Array:
        p, s = x[:nm].reshape(n, m), x[nm:]
        out, ds = rates(p, np.zeros((n, m)), s)
        return np.concatenate([out.ravel(), ds])

    return f1


# --- range bias: every agent sees every distance longer by its own b_i ----------------------------


def biased_measurements(
    edges: Sequence[tuple[int, int]], p: Array, d2: Array, mu: Array, bias: Array
) -> list[tuple[Array, Array, float, float]]:
    """Per edge k: (z_k as the tail sees it, as the head sees it, the tail's own error, the head's).

    Each end measures the true direction with length ||z_k|| + b_end; the tail prescribes d_k² - mu_k
    and the head d_k² (eq. mu).
    """
    out = []
    for k, (t, h) in enumerate(edges):
        z = p[t] - p[h]
        r = float(np.linalg.norm(z))
        zt, zh = z * (r + bias[t]) / r, z * (r + bias[h]) / r
        out.append((zt, zh, (r + bias[t]) ** 2 - (d2[k] - mu[k]), (r + bias[h]) ** 2 - d2[k]))
    return out


def biased_u(
    edges: Sequence[tuple[int, int]],
    p: Array,
    v: Array,
    d2: Array,
    mu: Array,
    bias: Array,
    c1: float,
    c2: float,
    A: Array | None = None,
    mu_hat: Array | None = None,
) -> Array:
    """u_i = -c1 v_i - c2 Σ_k b_ik ẑ_k⁽ⁱ⁾ e_k⁽ⁱ⁾ + Σ_k a_ik ẑ_k⁽ⁱ⁾ with each agent's own measurements
    (the tail's error less mu_hat_k when it estimates), edge by edge."""
    u = -c1 * np.array(v, dtype=np.float64)
    for k, (zt, zh, et, eh) in enumerate(biased_measurements(edges, p, d2, mu, bias)):
        t, h = edges[k]
        et = et - (mu_hat[k] if mu_hat is not None else 0.0)
        u[t] -= c2 * zt * et
        u[h] += c2 * zh * eh
        if A is not None:
            u[t] += A[t, k] * zt
            u[h] += A[h, k] * zh
    return u


def lyapunov(variant: str, B: Array, p: Array, v: Array, s: Array, d2: Array, mismatch: Array, c2: float,
             A_v: Array | None = None, P: Array | None = None, shape: Array | None = None) -> float:
    """The paper's Lyapunov functions, written out from z = B̄ᵀ p edge by edge (NaN where none).

    gradient (eq. phi, mismatch 0), estimator-velocity (eq. Vdest), estimator-gain (eq. Vh2 with
    the given P, v in the best-aligned frame of ``shape`` by scipy's orthogonal Procrustes),
    motion (eq. Vmot, epsilon 0), first-order gradient and motion (c2/4 ||e||²).
    """
    import scipy.linalg

    m = p.shape[1]
    z = z_of(B, p)
    e = errors(z, d2, m)
    shape_energy = c2 / 4 * float(e @ e)
    if variant in ("gradient", "first-order-gradient") and np.any(mismatch != 0):
        return float("nan")
    if variant == "gradient":
        return 0.5 * float(np.sum(v * v)) + shape_energy
    if variant in ("first-order-gradient", "first-order-motion"):
        return shape_energy
    if variant == "estimator-velocity":
        xi = mismatch - s
        return 0.5 * float(np.sum(v * v)) + shape_energy + c2 / 2 * float(xi @ xi)
    if variant == "estimator-gain":
        if P is None or shape is None:
            return float("nan")
        R, _ = scipy.linalg.orthogonal_procrustes(p - p.mean(axis=0), shape - shape.mean(axis=0))
        x = np.concatenate([stacked(v @ R), e])
        h = e + mismatch - s
        return float(x @ P @ x) + 0.5 * float(h @ h)
    if variant.startswith("motion"):
        assert A_v is not None
        ev = stacked(v) - bar(A_v, m) @ z
        return 0.5 * float(ev @ ev) + shape_energy
    raise AssertionError(variant)
