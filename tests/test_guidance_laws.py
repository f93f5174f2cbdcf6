"""Formation laws against the paper's formulas, their symmetries, their Lyapunov functions, and the
paper's estimator experiments (Theorems est and est2) and the mismatched gradient law."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given, settings
from hypothesis import strategies as st

from guidance import shapes
from guidance.analysis import check_assumption1, rigid_body_fit
from guidance.graph import Graph, relative_positions, squared_errors
from guidance.laws import (
    FirstOrderGradientLaw,
    FirstOrderMotionLaw,
    Formation,
    GainEstimatorLaw,
    GradientLaw,
    Law,
    MotionLaw,
    VelocityEstimatorLaw,
)
from guidance.motion import MotionParameters
from guidance.rigidity import henneberg_2d, tetrahedral_insertion
from tests import reference as ref

Array = np.ndarray
VARIANTS = ["gradient", "estimator-velocity", "estimator-gain", "motion-distributed", "motion-full",
            "first-order-gradient", "first-order-motion"]  # fmt: skip


# --- building laws and their references --------------------------------------------------------


@dataclass
class Setup:
    """A law, the data it was built from, and a state at which to evaluate it."""

    law: Any
    variant: str
    shape: Array
    graph: Graph
    mu: Array
    c1: float
    c2: float
    kappa: float
    params: MotionParameters
    p: Array
    v: Array
    s: Array


def framework(m: int, n: int, rng: np.random.Generator, side: float = 2.0) -> tuple[Array, Graph]:
    if m == 2:
        return henneberg_2d(n, rng, side=side)
    return tetrahedral_insertion(max(n, 4), rng, side=side)


def make_law(
    variant: str, shape: Array, graph: Graph, mu: Array, c1: float, c2: float, kappa: float, params: MotionParameters
) -> Any:
    f = Formation(graph, shape, mu)
    if variant == "gradient":
        return GradientLaw(f, c1=c1, c2=c2)
    if variant == "estimator-velocity":
        return VelocityEstimatorLaw(f, c1=c1, c2=c2)
    if variant == "estimator-gain":
        return GainEstimatorLaw(f, c1=c1, c2=c2, kappa=kappa)
    if variant == "motion-distributed":
        return MotionLaw(f, c1=c1, c2=c2, params=params, acceleration_term="distributed")
    if variant == "motion-full":
        return MotionLaw(f, c1=c1, c2=c2, params=params, acceleration_term="full")
    if variant == "first-order-gradient":
        return FirstOrderGradientLaw(f, c1=c1, c2=c2)
    if variant == "first-order-motion":
        return FirstOrderMotionLaw(f, c1=c1, c2=c2, params=params)
    raise AssertionError(variant)


def setup(variant: str, shape: Array, graph: Graph, rng: np.random.Generator) -> Setup:
    n, m = shape.shape
    E = graph.num_edges
    scale = float(np.abs(shape).max())
    mu = rng.normal(0, 0.3, E) * scale
    c1, c2, kappa = (float(x) for x in rng.uniform(0.3, 3.0, 3))
    params = MotionParameters(rng.normal(0, 0.2, E), rng.normal(0, 0.2, E))
    law = make_law(variant, shape, graph, mu, c1, c2, kappa, params)
    Q = np.linalg.qr(rng.normal(size=(m, m)))[0]
    p = shape @ Q.T + rng.normal(0, 0.2 * scale, (n, m)) + rng.normal(0, 3 * scale, m)
    v = rng.normal(0, scale, (n, m))
    s = rng.normal(0, scale, law.state_size)
    return Setup(law, variant, shape, graph, mu, c1, c2, kappa, params, p, v, s)


def reference_rates(
    S: Setup, p: Array | None = None, v: Array | None = None, s: Array | None = None
) -> tuple[Array, Array]:
    p = S.p if p is None else p
    v = S.v if v is None else v
    s = S.s if s is None else s
    B = ref.incidence(S.graph.n, S.graph.edges)
    d2 = ref.squared_distances(B, S.shape)
    none = np.zeros(0)
    if S.variant == "gradient":
        return ref.gradient_u(B, p, v, d2, S.mu, S.c1, S.c2), none
    if S.variant == "estimator-velocity":
        return ref.velocity_estimator(B, p, v, s, d2, S.mu, S.c1, S.c2)
    if S.variant == "estimator-gain":
        return ref.gain_estimator(B, p, v, s, d2, S.mu, S.c1, S.c2, S.kappa)
    A_v = ref.motion_matrix(B, S.params.mu, S.params.mu_tilde)
    if S.variant == "first-order-gradient":
        return ref.first_order_gradient_v(B, p, d2, S.mu, S.c2), none
    if S.variant == "first-order-motion":
        return ref.first_order_motion_v(B, p, d2, S.mu, A_v, S.c2), none
    A_a = ref.acceleration_matrix(B, A_v)
    if S.variant == "motion-distributed":
        z_star = ref.z_of(B, S.shape).reshape(-1, S.shape.shape[1])
        A_a, exact = ref.distributed_acceleration_matrix(B, A_a, z_star)
        assert S.law.exact_distributed is exact
    return ref.motion_u(B, p, v, d2, S.mu, S.c1 * A_v + A_a, S.c1, S.c2), none


def assert_rates_close(got: tuple[Array, Array], want: tuple[Array, Array], rtol: float = 1e-10) -> None:
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape
        scale = max(1.0, float(np.abs(w).max(initial=0.0)))
        np.testing.assert_allclose(g, w, rtol=0, atol=rtol * scale)


# --- against the reference ---------------------------------------------------------------------


LAW_NAMES = ("gradient", "estimator-velocity", "estimator-gain", "motion", "first-order-gradient",
             "first-order-motion")


def test_law_names() -> None:
    """Each law's name, order and declared capabilities (what the registry reads, never the name)."""
    rng = np.random.default_rng(0)
    shape, graph = framework(2, 5, rng)
    names = set()
    for variant in VARIANTS:
        law = setup(variant, shape, graph, rng).law
        assert isinstance(law, Law)
        names.add(law.name)
        assert law.order == (1 if variant.startswith("first-order") else 2)
        assert law.state_size == (graph.num_edges if variant.startswith("estimator") else 0)
        assert law.has_estimator == variant.startswith("estimator")
        assert law.has_motion == ("motion" in variant)
        assert (law.mu_hat(law.initial_state()) is not None) == law.has_estimator
    assert names == set(LAW_NAMES)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(VARIANTS), st.sampled_from([2, 3]), st.integers(3, 9), st.integers(0, 2**32 - 1))
def test_laws_equal_reference_small(variant: str, m: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    shape, graph = framework(m, n, rng, side=float(rng.uniform(0.5, 30)))
    S = setup(variant, shape, graph, rng)
    assert_rates_close(S.law.rates(S.p, S.v, S.s), reference_rates(S))


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("m", [2, 3])
def test_laws_equal_reference_complete_graphs(variant: str, m: int) -> None:
    """Triangle / K4 in 2D and the tetrahedron / K5 in 3D: the distributed A_s is exact there."""
    rng = np.random.default_rng(7)
    for n in (m + 1, m + 2):
        shape = rng.normal(size=(n, m)) * 5
        edges = [(i, j) if rng.random() < 0.5 else (j, i) for i in range(n) for j in range(i + 1, n)]
        S = setup(variant, shape, Graph.from_edges(edges, n), rng)
        assert_rates_close(S.law.rates(S.p, S.v, S.s), reference_rates(S))
        if variant == "motion-distributed":
            assert S.law.exact_distributed


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("m", [2, 3])
def test_laws_equal_reference_large_sparse(variant: str, m: int) -> None:
    """n = 300: the laws switch to sparse (CSR) products; the dense Kronecker reference agrees."""
    rng = np.random.default_rng(300 + m)
    shape, graph = framework(m, 300, rng, side=5.0)
    S = setup(variant, shape, graph, rng)
    assert scipy.sparse.issparse(S.law._Bt) and scipy.sparse.issparse(S.law._S1)
    assert_rates_close(S.law.rates(S.p, S.v, S.s), reference_rates(S), rtol=1e-9)


def reference_lyapunov(S: Setup, p: Array, v: Array, s: Array) -> float:
    B = ref.incidence(S.graph.n, S.graph.edges)
    A_v = ref.motion_matrix(B, S.params.mu, S.params.mu_tilde)
    P = getattr(S.law, "_P", None)
    return ref.lyapunov(S.variant, B, p, v, s, ref.squared_distances(B, S.shape), S.mu, S.c2, A_v, P, S.shape)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize(("m", "n"), [(2, 5), (3, 6), (2, 300), (3, 300)])
@pytest.mark.parametrize("mismatched", [False, True])
def test_lyapunov_samples_equal_the_reference_sample_by_sample(variant: str, m: int, n: int, mismatched: bool) -> None:
    """K states at once (the loop evaluates a block of samples in one call) against the slow
    reference at each: samples must not mix, and sparse (n = 300) products agree with dense."""
    rng = np.random.default_rng(n + 10 * m)
    shape, graph = framework(m, n, rng, side=3.0)
    S = setup(variant, shape, graph, rng)
    if not mismatched:
        S.mu[:] = 0.0
        S.law = make_law(variant, shape, graph, S.mu, S.c1, S.c2, S.kappa, S.params)
    K = 5
    Q = [np.linalg.qr(rng.normal(size=(m, m)))[0] for _ in range(K)]
    P = np.stack([S.p @ q.T + rng.normal(0, 0.1, (n, m)) for q in Q])
    V = S.v + rng.normal(0, 0.5, (K, n, m))
    Sx = S.s + rng.normal(0, 0.5, (K, S.s.size))
    got = S.law.lyapunov_samples(P, V, Sx)
    assert got.shape == (K,)
    want = np.array([reference_lyapunov(S, P[k], V[k], Sx[k]) for k in range(K)])
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got[~np.isnan(got)], want[~np.isnan(want)], rtol=1e-9)
    assert S.law.lyapunov(P[2], V[2], Sx[2]) == pytest.approx(got[2], rel=1e-12, nan_ok=True)
    if variant == "estimator-gain":  # a local function: only with Assumption 1, for small formations
        defined = S.law._P is not None
    else:  # the gradient laws have none with mismatches
        defined = not (mismatched and variant in ("gradient", "first-order-gradient"))
    assert np.isfinite(got).all() == defined


def test_gain_estimator_lyapunov_samples_on_the_reversed_hexagon() -> None:
    """Where Theorem est2's P exists (Assumption 1 holds), K samples at once against the reference."""
    hexagon = shapes.paper_hexagon(50)
    graph = hexagon.graph.reversed()
    law = GainEstimatorLaw(Formation(graph, hexagon.points, PAPER_MU_HEX), c1=1.0, c2=1.0)
    assert law._P is not None
    rng = np.random.default_rng(4)
    K = 6
    P = np.stack([hexagon.points @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]).T
                  + rng.normal(0, 1.0, (6, 2)) + rng.normal(0, 40, 2) for a in rng.uniform(0, 6.3, K)])
    V = rng.normal(0, 1.0, (K, 6, 2))
    Sx = PAPER_MU_HEX + rng.normal(0, 0.5, (K, graph.num_edges))
    got = law.lyapunov_samples(P, V, Sx)
    B = ref.incidence(graph.n, graph.edges)
    d2 = ref.squared_distances(B, hexagon.points)
    want = [ref.lyapunov("estimator-gain", B, P[k], V[k], Sx[k], d2, PAPER_MU_HEX, 1.0, P=law._P,
                         shape=hexagon.points) for k in range(K)]
    np.testing.assert_allclose(got, want, rtol=1e-10)
    assert np.all(got > 0)


def test_small_laws_use_dense_products() -> None:
    rng = np.random.default_rng(1)
    shape, graph = framework(2, 6, rng)
    law = setup("gradient", shape, graph, rng).law
    assert isinstance(law._Bt, np.ndarray)


def test_gradient_law_vanishes_at_the_desired_shape() -> None:
    rng = np.random.default_rng(3)
    for m in (2, 3):
        shape, graph = framework(m, 7, rng)
        Q = np.linalg.qr(rng.normal(size=(m, m)))[0]
        p = shape @ Q.T + rng.normal(size=m)
        f = Formation(graph, shape, np.zeros(graph.num_edges))
        u, _ = GradientLaw(f).rates(p, np.zeros_like(p), np.zeros(0))
        np.testing.assert_allclose(u, 0, atol=1e-12)
        # with mismatches, only the tails push: u_i = -Σ_{k: tail i} z_k mu_k
        mu = rng.normal(size=graph.num_edges)
        u, _ = GradientLaw(Formation(graph, shape, mu), c2=2.0).rates(p, np.zeros_like(p), np.zeros(0))
        z = relative_positions(p, graph)
        want = np.zeros_like(p)
        for k, (t, _h) in enumerate(graph.edges):
            want[t] -= 2.0 * z[k] * mu[k]
        np.testing.assert_allclose(u, want, atol=1e-12)


def test_estimators_at_equilibrium() -> None:
    """At the desired shape, at rest, with mu_hat = mu: both estimators and the control are at rest."""
    rng = np.random.default_rng(4)
    tet = shapes.tetrahedron(3.0)  # the paper's B passes Assumption 1, so est2 has its P
    shape, graph = tet.points, tet.graph
    mu = rng.normal(size=graph.num_edges)
    f = Formation(graph, shape, mu)
    p = shape + 1.0
    for law in (VelocityEstimatorLaw(f), GainEstimatorLaw(f, kappa=3.0)):
        u, ds = law.rates(p, np.zeros_like(p), mu.copy())
        np.testing.assert_allclose(u, 0, atol=1e-12)
        np.testing.assert_allclose(ds, 0, atol=1e-12)
        np.testing.assert_array_equal(law.mu_hat(mu), mu)
        assert law.lyapunov(p, np.zeros_like(p), mu) == pytest.approx(0.0, abs=1e-20)
    assert GradientLaw(f).mu_hat(np.zeros(0)) is None


def test_initial_states() -> None:
    rng = np.random.default_rng(5)
    shape, graph = framework(2, 5, rng)
    f = Formation(graph, shape, np.zeros(graph.num_edges))
    mu0 = rng.normal(size=graph.num_edges)
    np.testing.assert_array_equal(VelocityEstimatorLaw(f).initial_state(), np.zeros(graph.num_edges))
    np.testing.assert_array_equal(VelocityEstimatorLaw(f, mu_hat0=mu0).initial_state(), mu0)
    np.testing.assert_array_equal(GainEstimatorLaw(f, mu_hat0=mu0).initial_state(), mu0)
    assert GradientLaw(f).initial_state().shape == (0,)


def test_formation_validates_its_input() -> None:
    g = Graph.from_edges([(0, 1), (1, 2), (2, 0)], 3)
    with pytest.raises(ValueError):
        Formation(g, np.zeros((4, 2)), np.zeros(3))
    with pytest.raises(ValueError):
        Formation(g, np.zeros((3, 2)), np.zeros(2))
    f = Formation(g, np.array([[0.0, 0], [3, 0], [0, 4]]), np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(f.d2_head, [9, 25, 16])
    np.testing.assert_allclose(f.d2_tail, [8, 23, 13])
    np.testing.assert_allclose(f.d_head, [3, 5, 4])


# --- symmetries --------------------------------------------------------------------------------


def rotation(m: int, angles: list[float]) -> Array:
    if m == 2:
        c, s = np.cos(angles[0]), np.sin(angles[0])
        return np.array([[c, -s], [s, c]])
    q = np.array(angles[:4])
    q = q / np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


_angles = st.lists(st.floats(-np.pi, np.pi), min_size=4, max_size=4).filter(lambda a: np.linalg.norm(a[:4]) > 0.1)


@settings(max_examples=30, deadline=None)
@given(
    st.sampled_from(VARIANTS),
    st.sampled_from([2, 3]),
    st.integers(0, 2**32 - 1),
    _angles,
    st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
)
def test_rotation_and_translation_equivariance(
    variant: str, m: int, seed: int, angles: list[float], shift: list[float]
) -> None:
    rng = np.random.default_rng(seed)
    shape, graph = framework(m, int(rng.integers(3, 8)), rng)
    S = setup(variant, shape, graph, rng)
    Q = rotation(m, angles)
    np.testing.assert_allclose(Q @ Q.T, np.eye(m), atol=1e-12)
    assert np.linalg.det(Q) == pytest.approx(1.0)
    t = np.array(shift[:m])
    out, ds = S.law.rates(S.p, S.v, S.s)
    out2, ds2 = S.law.rates(S.p @ Q.T + t, S.v @ Q.T, S.s)
    scale = max(1.0, float(np.abs(out).max()))
    np.testing.assert_allclose(out2, out @ Q.T, rtol=0, atol=1e-9 * scale)  # outputs rotate
    np.testing.assert_allclose(ds2, ds, rtol=0, atol=1e-9 * max(1.0, float(np.abs(ds).max(initial=0))))  # invariant
    V, V2 = S.law.lyapunov(S.p, S.v, S.s), S.law.lyapunov(S.p @ Q.T + t, S.v @ Q.T, S.s)
    if np.isnan(V):
        assert np.isnan(V2)
    else:
        assert V2 == pytest.approx(V, rel=1e-9, abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(VARIANTS), st.sampled_from([2, 3]), st.integers(0, 2**32 - 1))
def test_relabelling_agents_and_edges(variant: str, m: int, seed: int) -> None:
    """Permute agents (π) and the edge order (σ) consistently: everything permutes along."""
    rng = np.random.default_rng(seed)
    shape, graph = framework(m, int(rng.integers(3, 9)), rng)
    S = setup(variant, shape, graph, rng)
    n, E = graph.n, graph.num_edges
    pi = rng.permutation(n)  # new label of old agent i is pi[i]
    sigma = rng.permutation(E)  # new edge j is old edge sigma[j]
    edges = [(int(pi[graph.tails[k]]), int(pi[graph.heads[k]])) for k in sigma]
    g2 = Graph.from_edges(edges, n)
    inv = np.argsort(pi)  # old agent of new label
    params2 = MotionParameters(S.params.mu[sigma], S.params.mu_tilde[sigma])
    law2 = make_law(variant, shape[inv], g2, S.mu[sigma], S.c1, S.c2, S.kappa, params2)
    out, ds = S.law.rates(S.p, S.v, S.s)
    out2, ds2 = law2.rates(S.p[inv], S.v[inv], S.s[sigma] if S.s.size else S.s)
    scale = max(1.0, float(np.abs(out).max()))
    np.testing.assert_allclose(out2, out[inv], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(
        ds2, ds[sigma] if ds.size else ds, rtol=0, atol=1e-9 * max(1.0, float(np.abs(ds).max(initial=0)))
    )
    V, V2 = S.law.lyapunov(S.p, S.v, S.s), law2.lyapunov(S.p[inv], S.v[inv], S.s[sigma] if S.s.size else S.s)
    assert (np.isnan(V) and np.isnan(V2)) or V2 == pytest.approx(V, rel=1e-8)


def test_reversing_an_edge_moves_the_estimator() -> None:
    """Not a symmetry: the tail is the agent that applies the mismatch (eq. mu)."""
    g = Graph.from_edges([(0, 1)], 2)
    shape = np.array([[0.0, 0.0], [1.0, 0.0]])
    p = np.array([[0.0, 0.0], [2.0, 0.0]])  # z = p0 - p1 = (-2, 0), e = 4 - 1 = 3
    for graph, tail in ((g, 0), (g.reversed(), 1)):
        u, _ = GradientLaw(Formation(graph, shape, np.array([1.0]))).rates(p, np.zeros((2, 2)), np.zeros(0))
        z = p[graph.tails[0]] - p[graph.heads[0]]
        # the tail uses e + mu = 4, the head e = 3, each along ±z
        np.testing.assert_allclose(u[tail], -z * 4.0)
        np.testing.assert_allclose(u[1 - tail], z * 3.0)


# --- Lyapunov functions along RK4 trajectories ----------------------------------------------------


DT = 1e-3


def _small_framework(m: int) -> tuple[Array, Graph]:
    """Fixed, unit-sized minimally rigid frameworks (a pentagon, a triangular bipyramid), so the
    finite-difference tolerances do not depend on the random constructions."""
    if m == 2:
        s = shapes.regular_polygon(5, 1.0)
        return s.points, s.graph
    base = shapes.regular_polygon(3, 1.0).points
    pts = np.vstack([np.hstack([base, np.zeros((3, 1))]), [[0.05, 0.0, 0.8], [0.0, 0.05, -0.9]]])
    edges = [(0, 1), (1, 2), (2, 0), (0, 3), (3, 1), (2, 3), (4, 0), (1, 4), (4, 2)]
    return pts, Graph.from_edges(edges, 5)


def _trajectory(law: Any, p0: Array, v0: Array, s0: Array, steps: int) -> tuple[Array, Array, Array]:
    n, m = p0.shape
    x0 = np.concatenate([p0.ravel(), v0.ravel(), s0]) if law.order == 2 else np.concatenate([p0.ravel(), s0])
    xs = ref.rk4(ref.closed_loop(law, n, m), x0, DT, steps)
    P = xs[:, : n * m].reshape(-1, n, m)
    if law.order == 2:
        return P, xs[:, n * m : 2 * n * m].reshape(-1, n, m), xs[:, 2 * n * m :]
    return P, np.zeros_like(P), xs[:, n * m :]


def _check_rate(V: Array, rate: Array) -> None:
    """Finite differences of V match rate to ~1e-6 of its scale; V never increases.

    Fourth-order central differences (error dt⁴/30 |V⁽⁵⁾|): the 2-point one's dt²/6 |V⁽³⁾| is
    1e-6 to 6e-5 of the rate here (measured) and would only measure itself; this one
    leaves ~1e-11 to 1e-8.
    """
    dV = (-V[4:] + 8 * V[3:-1] - 8 * V[1:-3] + V[:-4]) / (12 * DT)
    scale = float(np.abs(rate).max())
    assert scale > 0
    assert np.abs(dV - rate[2:-2]).max() <= 1e-6 * scale
    # the integrated balance, by Simpson's rule over the whole run
    k = (len(V) - 1) // 2 * 2
    simpson = DT / 3 * (rate[0] + 4 * rate[1:k:2].sum() + 2 * rate[2 : k - 1 : 2].sum() + rate[k])
    assert V[k] - V[0] == pytest.approx(simpson, rel=1e-8, abs=1e-12 * V[0])
    assert np.diff(V).max() <= 1e-12 * V[0]


@pytest.mark.parametrize("m", [2, 3])
@pytest.mark.parametrize("seed", [0, 1])
def test_theorem_est_lyapunov_rate(m: int, seed: int) -> None:
    """V = ½||v||² + c2/4 ||e||² + c2/2 ||mu - mu_hat||² has dV/dt = -c1 ||v||² (eq. Vdest)."""
    rng = np.random.default_rng(seed)
    shape, graph = _small_framework(m)
    c1, c2 = (float(x) for x in rng.uniform(0.5, 1.5, 2))
    mu = rng.normal(0, 0.2, graph.num_edges)
    law = VelocityEstimatorLaw(Formation(graph, shape, mu), c1=c1, c2=c2)
    p0 = shape + rng.normal(0, 0.15, shape.shape)
    P, Vel, Sx = _trajectory(law, p0, rng.normal(0, 0.3, shape.shape), rng.normal(0, 0.3, graph.num_edges), 2000)
    V = np.array([law.lyapunov(p, v, s) for p, v, s in zip(P, Vel, Sx, strict=True)])
    # the value itself is the paper's V
    B = ref.incidence(graph.n, graph.edges)
    d2 = ref.squared_distances(B, shape)
    e0 = ref.errors(ref.z_of(B, P[0]), d2, m)
    assert V[0] == pytest.approx(
        0.5 * np.sum(Vel[0] ** 2) + c2 / 4 * np.sum(e0**2) + c2 / 2 * np.sum((mu - Sx[0]) ** 2), rel=1e-12
    )
    _check_rate(V, -c1 * np.sum(Vel**2, axis=(1, 2)))


@pytest.mark.parametrize("m", [2, 3])
def test_gradient_energy_rate(m: int) -> None:
    """φ = ½||v||² + c2/4||e||² with mismatch 0: dφ/dt = -c1 ||v||² ≤ 0."""
    rng = np.random.default_rng(10 + m)
    shape, graph = _small_framework(m)
    c1, c2 = 0.7, 1.3
    law = GradientLaw(Formation(graph, shape, np.zeros(graph.num_edges)), c1=c1, c2=c2)
    P, Vel, _ = _trajectory(
        law, shape + rng.normal(0, 0.15, shape.shape), rng.normal(0, 0.3, shape.shape), np.zeros(0), 2000
    )
    V = np.array([law.lyapunov(p, v, np.zeros(0)) for p, v in zip(P, Vel, strict=True)])
    _check_rate(V, -c1 * np.sum(Vel**2, axis=(1, 2)))
    # with a mismatch there is no Lyapunov function
    mism = GradientLaw(Formation(graph, shape, np.full(graph.num_edges, 0.1)))
    assert np.isnan(mism.lyapunov(P[0], Vel[0], np.zeros(0)))


def test_first_order_gradient_lyapunov_rate() -> None:
    """V = c2/4 ||e||², p' = -c2 B̄ D_z e: dV/dt = -c2² ||B̄ D_z e||²."""
    rng = np.random.default_rng(21)
    shape, graph = _small_framework(2)
    c2 = 0.8
    law = FirstOrderGradientLaw(Formation(graph, shape, np.zeros(graph.num_edges)), c2=c2)
    P, _, _ = _trajectory(law, shape + rng.normal(0, 0.15, shape.shape), np.zeros(0), np.zeros(0), 1500)
    V = np.array([law.lyapunov(p, np.zeros_like(p), np.zeros(0)) for p in P])
    B = ref.incidence(graph.n, graph.edges)
    d2 = ref.squared_distances(B, shape)
    rate = np.array([-np.sum(ref.first_order_gradient_v(B, p, d2, np.zeros(graph.num_edges), c2) ** 2) for p in P])
    _check_rate(V, rate)


def test_motion_lyapunov_is_zero_on_the_desired_motion() -> None:
    """eq. (Vmot), epsilon = 0: V = c2/4 ||e||² + ½ ||v - Ā_v z||² vanishes exactly on v = Ā_v z*."""
    rng = np.random.default_rng(8)
    shape, graph = framework(3, 6, rng)
    params = MotionParameters(rng.normal(size=graph.num_edges), rng.normal(size=graph.num_edges))
    law = MotionLaw(Formation(graph, shape, np.zeros(graph.num_edges)), params=params, c2=2.0)
    B = ref.incidence(graph.n, graph.edges)
    A_v = ref.motion_matrix(B, params.mu, params.mu_tilde)
    v_star = (ref.bar(A_v, 3) @ ref.z_of(B, shape)).reshape(-1, 3)
    assert law.lyapunov(shape, v_star, np.zeros(0)) == pytest.approx(0.0, abs=1e-20)
    dv = rng.normal(size=shape.shape)
    p = shape + rng.normal(0, 0.1, shape.shape)
    e = ref.errors(ref.z_of(B, p), ref.squared_distances(B, shape), 3)
    ev = v_star + dv - (ref.bar(A_v, 3) @ ref.z_of(B, p)).reshape(-1, 3)
    assert law.lyapunov(p, v_star + dv, np.zeros(0)) == pytest.approx(0.5 * np.sum(ev**2) + 0.5 * np.sum(e**2))


# --- Theorem est2's local Lyapunov function --------------------------------------------------------


def test_gain_estimator_lyapunov_needs_assumption1() -> None:
    hexagon = shapes.paper_hexagon(50)
    mu = np.zeros(9)
    printed = GainEstimatorLaw(Formation(hexagon.graph, hexagon.points, mu))
    reversed_ = GainEstimatorLaw(Formation(hexagon.graph.reversed(), hexagon.points, mu))
    p, v = hexagon.points, np.zeros((6, 2))
    assert np.isnan(printed.lyapunov(p, v, mu))  # F has an eigenvalue at 0: no P
    assert reversed_.lyapunov(p, v, mu) == pytest.approx(0.0, abs=1e-20)
    # positive definite around the equilibrium (in v, e and h)
    rng = np.random.default_rng(0)
    for _ in range(20):
        dp, dv, ds = rng.normal(0, 0.05, (6, 2)), rng.normal(0, 0.05, (6, 2)), rng.normal(0, 0.05, 9)
        assert reversed_.lyapunov(p + dp, v + dv, mu + ds) > 0
    # ½||h||² is its h part: at e = 0, v = 0 it is all there is
    assert reversed_.lyapunov(p, v, mu + 0.3) == pytest.approx(0.5 * 9 * 0.09)


@pytest.mark.parametrize("angle", [0.3, np.pi / 2, 2.5])
def test_gain_estimator_lyapunov_is_frame_independent(angle: float) -> None:
    """The equilibrium set is every rotation of z*: V must not depend on the world frame."""
    hexagon = shapes.paper_hexagon(50)
    law = GainEstimatorLaw(Formation(hexagon.graph.reversed(), hexagon.points, PAPER_MU_HEX), kappa=2.0)
    rng = np.random.default_rng(3)
    p = hexagon.points + rng.normal(0, 0.5, (6, 2))
    v = rng.normal(0, 0.5, (6, 2))
    s = PAPER_MU_HEX + rng.normal(0, 0.5, 9)
    Q = rotation(2, [angle])
    V = law.lyapunov(p, v, s)
    assert V > 0
    assert law.lyapunov(p @ Q.T + [30.0, -70.0], v @ Q.T, s) == pytest.approx(V, rel=1e-9)
    # at rest on a rotated copy of the desired shape with mu_hat = mu: the equilibrium, V = 0
    assert law.lyapunov(hexagon.points @ Q.T, np.zeros((6, 2)), PAPER_MU_HEX) == pytest.approx(0.0, abs=1e-18)


def test_gain_estimator_lyapunov_decreases_near_equilibrium_with_large_gain() -> None:
    """With kappa large (Theorem est2's kappa > kappa*), V decreases along a trajectory near z*."""
    hexagon = shapes.paper_hexagon(50)
    mu = 0.1 * np.array([-0.43, 7.09, 0.08, -1.19, -5.55, -0.574, 7.33, 1.85, -1.05])
    law = GainEstimatorLaw(Formation(hexagon.graph.reversed(), hexagon.points, mu), kappa=10.0)
    rng = np.random.default_rng(1)
    t = np.linspace(0, 20, 201)
    x0 = np.concatenate(
        [(hexagon.points + rng.normal(0, 0.01, (6, 2))).ravel(), rng.normal(0, 0.01, 12), mu + rng.normal(0, 0.01, 9)]
    )
    xs = ref.dop853(ref.closed_loop(law, 6, 2), x0, 20.0, t_eval=t)
    V = np.array([law.lyapunov(x[:12].reshape(6, 2), x[12:24].reshape(6, 2), x[24:]) for x in xs])
    assert V[-1] < 1e-12 * V[0]
    assert V[-1] < V[100] < V[0]


# --- the paper's experiments -----------------------------------------------------------------------


PAPER_MU_TET = np.array([12.14, -41.12, -16.64, -5.91, 0.45, 18.41])
PAPER_MU_HEX = 0.1 * np.array([-0.43, 7.09, 0.08, -1.19, -5.55, -0.574, 7.33, 1.85, -1.05])


def _split(x: Array, n: int, m: int) -> tuple[Array, Array, Array]:
    return x[: n * m].reshape(n, m), x[n * m : 2 * n * m].reshape(n, m), x[2 * n * m :]


def _initial_speeds_below(rng: np.random.Generator, n: int, m: int, vmax: float) -> Array:
    d = rng.normal(size=(n, m))
    return d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0, vmax, (n, 1))


def _theorem_est_tetrahedron(seed: int) -> None:
    tet = shapes.tetrahedron(70)
    np.testing.assert_array_equal(tet.graph.B, shapes.PAPER_TETRAHEDRON_B)
    law = VelocityEstimatorLaw(Formation(tet.graph, tet.points, PAPER_MU_TET))
    rng = np.random.default_rng(seed)
    p0 = rng.uniform(0, 100, (4, 3))
    v0 = _initial_speeds_below(rng, 4, 3, 2.0)
    x = ref.dop853(ref.closed_loop(law, 4, 3), np.concatenate([p0.ravel(), v0.ravel(), np.zeros(6)]), 100.0)[-1]
    p, v, mu_hat = _split(x, 4, 3)
    e = squared_errors(relative_positions(p, tet.graph), law.formation.d2_head)
    assert np.abs(mu_hat - PAPER_MU_TET).max() < 1e-6
    assert np.abs(e).max() < 1e-6
    assert np.linalg.norm(v, axis=1).max() < 1e-6
    np.testing.assert_allclose(np.linalg.norm(relative_positions(p, tet.graph), axis=1), 70, atol=1e-8)


@pytest.mark.parametrize("seed", [0, 1])
def test_theorem_est_tetrahedron(seed: int) -> None:
    """Theorem est on the paper's tetrahedron (side 70, B of eq. Bex1, mu of eq. muex), t = 100 s."""
    _theorem_est_tetrahedron(seed)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4, 5, 6])
def test_theorem_est_tetrahedron_more_seeds(seed: int) -> None:
    _theorem_est_tetrahedron(seed)


@pytest.mark.parametrize(
    "B", [shapes.PAPER_TRIANGLE_CYCLIC_B, shapes.PAPER_TRIANGLE_ACYCLIC_B], ids=["cyclic", "acyclic"]
)
def test_theorem_est_triangles(B: Array) -> None:
    """Theorem est: for triangles, e* = 0 and mu_hat* = mu, whichever agents estimate."""
    g = Graph.from_incidence(B)
    tri = shapes.regular_polygon(3, 4.0).points
    mu = np.array([0.8, -1.1, 0.5])
    law = VelocityEstimatorLaw(Formation(g, tri, mu))
    rng = np.random.default_rng(2)
    x0 = np.concatenate([(tri + rng.normal(0, 0.3, (3, 2))).ravel(), rng.normal(0, 0.3, 6), np.zeros(3)])
    p, v, mu_hat = _split(ref.dop853(ref.closed_loop(law, 3, 2), x0, 150.0)[-1], 3, 2)
    assert np.abs(squared_errors(relative_positions(p, g), law.formation.d2_head)).max() < 1e-7
    assert np.abs(mu_hat - mu).max() < 1e-7
    assert np.abs(v).max() < 1e-7


def _theorem_est2_hexagon(seed: int) -> None:
    hexagon = shapes.paper_hexagon(50)
    g = hexagon.graph.reversed()
    law = GainEstimatorLaw(Formation(g, hexagon.points, PAPER_MU_HEX), kappa=1.0)
    rng = np.random.default_rng(seed)
    p0 = hexagon.points + rng.normal(0, 2, (6, 2))
    v0 = rng.normal(0, 0.5, (6, 2))
    x = ref.dop853(ref.closed_loop(law, 6, 2), np.concatenate([p0.ravel(), v0.ravel(), np.zeros(9)]), 150.0)[-1]
    p, v, mu_hat = _split(x, 6, 2)
    e = squared_errors(relative_positions(p, g), law.formation.d2_head)
    assert np.abs(e).max() < 1e-6
    assert np.abs(mu_hat - PAPER_MU_HEX).max() < 1e-6
    assert np.abs(v).max() < 1e-6


def test_theorem_est2_reversed_hexagon() -> None:
    """Theorem est2 on the hexagon with every edge reversed (docs/paper.md, slip 2), kappa = 1, 150 s."""
    hexagon = shapes.paper_hexagon(50)
    assert check_assumption1(hexagon.points, hexagon.graph.reversed()).hurwitz
    _theorem_est2_hexagon(0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_theorem_est2_reversed_hexagon_more_seeds(seed: int) -> None:
    _theorem_est2_hexagon(seed)


@pytest.mark.slow
def test_theorem_est2_printed_hexagon_stalls() -> None:
    """The printed hexagon fails Assumption 1: the estimator stops with errors on edges 5, 6, 7
    (3-5, 2-5, 4-5, agent 5 heading three edges in 2D) while e + mu - mu_hat -> 0 (docs/paper.md, slip 2)."""
    hexagon = shapes.paper_hexagon(50)
    law = GainEstimatorLaw(Formation(hexagon.graph, hexagon.points, PAPER_MU_HEX), kappa=1.0)
    rng = np.random.default_rng(0)
    x0 = np.concatenate([(hexagon.points + rng.normal(0, 2, (6, 2))).ravel(), rng.normal(0, 0.5, 12), np.zeros(9)])
    xs = ref.dop853(ref.closed_loop(law, 6, 2), x0, 150.0, t_eval=[140.0, 150.0])
    es = []
    for x in xs:
        p, v, mu_hat = _split(x, 6, 2)
        e = squared_errors(relative_positions(p, hexagon.graph), law.formation.d2_head)
        es.append(e)
        assert np.abs(v).max() < 1e-6  # it stops...
        np.testing.assert_allclose(e + PAPER_MU_HEX - mu_hat, 0, atol=1e-6)  # ...with h = 0...
        assert np.abs(e[[4, 5, 6]]).min() > 1.0  # ...but distorted on the edges at agent 5
        np.testing.assert_allclose(e[[0, 1, 2, 3, 7, 8]], 0, atol=1e-6)
    np.testing.assert_allclose(es[0], es[1], atol=1e-6)


def test_mismatched_gradient_law_rigid_steady_motion() -> None:
    """eq. (umu) on the tetrahedron (side 25), small mismatches: the shape settles distorted but
    constant, the speeds settle to constant non-zero values and the motion is rigid (Section III)."""
    tet = shapes.tetrahedron(25)
    rng = np.random.default_rng(0)
    mu = rng.uniform(-0.5, 0.5, 6)
    law = GradientLaw(Formation(tet.graph, tet.points, mu))
    x0 = np.concatenate([(tet.points + rng.normal(0, 1, (4, 3))).ravel(), rng.normal(0, 0.5, 12)])
    xs = ref.dop853(ref.closed_loop(law, 4, 3), x0, 100.0, t_eval=[80.0, 90.0, 100.0])
    es, speeds, omegas, fits = [], [], [], []
    for x in xs:
        p, v, _ = _split(x, 4, 3)
        es.append(squared_errors(relative_positions(p, tet.graph), law.formation.d2_head))
        speeds.append(np.linalg.norm(v, axis=1))
        fit = rigid_body_fit(p, v)
        fits.append(fit.residual)
        omegas.append(fit.angular_velocity)
    assert np.abs(es[-1]).max() > 1e-2  # distorted
    np.testing.assert_allclose(es[0], es[-1], atol=1e-6)  # but constant
    assert speeds[-1].min() > 0.1  # moving
    np.testing.assert_allclose(speeds[0], speeds[-1], rtol=1e-6)  # at constant speeds
    assert max(fits) < 1e-6 * speeds[-1].max()  # as a rigid body
    np.testing.assert_allclose(omegas[0], omegas[-1], rtol=1e-6)  # with a constant angular velocity
    # the steady state is not a stop: the control balances -c1 v against the mismatch term
    p, v, _ = _split(xs[-1], 4, 3)
    u, _ = law.rates(p, v, np.zeros(0))
    np.testing.assert_allclose(np.einsum("ij,ij->i", u, v), 0, atol=1e-6 * speeds[-1].max() ** 2)  # |v| constant


def test_closed_loop_helper_is_the_double_integrator() -> None:
    """The test harness itself: p' = v, v' = u."""
    rng = np.random.default_rng(0)
    shape, graph = framework(2, 4, rng)
    law = GradientLaw(Formation(graph, shape, np.zeros(graph.num_edges)))
    f: Callable[[Array], Array] = ref.closed_loop(law, 4, 2)
    x = rng.normal(size=16)
    dx = f(x)
    np.testing.assert_array_equal(dx[:8], x[8:])
    np.testing.assert_array_equal(dx[8:], law.rates(x[:8].reshape(4, 2), x[8:].reshape(4, 2), np.zeros(0))[0].ravel())


# --- extensions: range bias, the printed sign of eq. (Vest) ---------------------------------------


@pytest.mark.parametrize("variant", VARIANTS)
def test_zero_range_bias_is_no_bias(variant: str) -> None:
    rng = np.random.default_rng(11)
    shape, graph = framework(3, 6, rng)
    S = setup(variant, shape, graph, rng)
    kwargs: dict[str, Any] = {"c1": S.c1, "c2": S.c2, "range_bias": np.zeros(graph.n)}
    if variant == "estimator-gain":
        kwargs["kappa"] = S.kappa
    if variant.startswith("motion") or variant == "first-order-motion":
        kwargs["params"] = S.params
    if variant.startswith("motion-"):
        kwargs["acceleration_term"] = variant.split("-")[1]
    cls = type(S.law)
    f = Formation(graph, shape, S.mu)
    if variant == "motion-full":  # a bias needs A on each agent's own edges
        with pytest.raises(ValueError, match="distributed"):
            cls(f, **kwargs)
        return
    assert_rates_close(cls(f, **kwargs).rates(S.p, S.v, S.s), S.law.rates(S.p, S.v, S.s), rtol=1e-12)
    with pytest.raises(ValueError, match="range_bias"):
        cls(f, **{**kwargs, "range_bias": np.zeros(graph.n + 1)})


@pytest.mark.parametrize("m", [2, 3])
def test_range_bias_equals_the_edge_by_edge_reference(m: int) -> None:
    rng = np.random.default_rng(12 + m)
    shape, graph = framework(m, 7, rng, side=3.0)
    E = graph.num_edges
    mu = rng.normal(0, 0.5, E)
    bias = rng.normal(0, 0.2, graph.n)
    f = Formation(graph, shape, mu)
    p = shape + rng.normal(0, 0.3, shape.shape)
    v = rng.normal(size=shape.shape)
    s = rng.normal(0, 0.5, E)
    B = graph.B
    d2 = ref.squared_distances(B, shape)
    edges = graph.edges
    u, _ = GradientLaw(f, c1=0.8, c2=1.7, range_bias=bias).rates(p, v, np.zeros(0))
    np.testing.assert_allclose(u, ref.biased_u(edges, p, v, d2, mu, bias, 0.8, 1.7), atol=1e-10)
    u, ds = VelocityEstimatorLaw(f, range_bias=bias).rates(p, v, s)
    np.testing.assert_allclose(u, ref.biased_u(edges, p, v, d2, mu, bias, 1.0, 1.0, mu_hat=s), atol=1e-10)
    meas = ref.biased_measurements(edges, p, d2, mu, bias)
    np.testing.assert_allclose(ds, [-meas[k][0] @ v[t] for k, (t, _h) in enumerate(edges)], atol=1e-10)
    u, ds = GainEstimatorLaw(f, kappa=2.0, range_bias=bias).rates(p, v, s)
    np.testing.assert_allclose(u, ref.biased_u(edges, p, v, d2, mu, bias, 1.0, 1.0, mu_hat=s), atol=1e-10)
    np.testing.assert_allclose(ds, [2.0 * (meas[k][2] - s[k]) for k in range(E)], atol=1e-10)
    prm = MotionParameters(rng.normal(0, 0.2, E), rng.normal(0, 0.2, E))
    law = MotionLaw(f, params=prm, range_bias=bias)
    u, _ = law.rates(p, v, np.zeros(0))
    np.testing.assert_allclose(u, ref.biased_u(edges, p, v, d2, mu, bias, 1.0, 1.0, A=law.A), atol=1e-10)


def test_uniform_range_bias_shrinks_the_formation() -> None:
    """Everyone reads every distance b too long: no disagreement, the equilibrium is the shape with
    every (equal) side d - b, at rest."""
    tet = shapes.tetrahedron(10.0)
    f = Formation(tet.graph, tet.points, np.zeros(6))
    law = GradientLaw(f, range_bias=np.full(4, 0.5))
    zero = np.zeros((4, 3))
    u, _ = law.rates(tet.points * 9.5 / 10.0, zero, np.zeros(0))
    np.testing.assert_allclose(u, 0, atol=1e-10)
    u, _ = law.rates(tet.points, zero, np.zeros(0))
    assert np.abs(u).max() > 1.0


def test_printed_estimator_sign_diverges() -> None:
    """docs/paper.md, slip 1: with d mu_hat_k/dt = +z_kᵀ v_tail (eq. Vest as printed) the paper's tetrahedron
    blows up within a second; with the minus sign of eq. (uhat) V decreases."""
    from scipy.integrate import solve_ivp

    tet = shapes.tetrahedron(70)
    rng = np.random.default_rng(0)
    x0 = np.concatenate([rng.uniform(0, 100, 12), _initial_speeds_below(rng, 4, 3, 2.0).ravel(), np.zeros(6)])
    for sign in (-1.0, 1.0):
        law = VelocityEstimatorLaw(Formation(tet.graph, tet.points, PAPER_MU_TET), sign=sign)
        f = ref.closed_loop(law, 4, 3)
        sol = solve_ivp(lambda t, x, f=f: f(x), (0.0, 1.0), x0, method="DOP853", rtol=1e-9, atol=1e-9)
        V0 = law.lyapunov(*_split(x0, 4, 3))
        V1 = law.lyapunov(*_split(sol.y[:, -1], 4, 3))
        if sign < 0:
            assert sol.success and V1 < V0
        else:
            assert not sol.success or V1 > 1e3 * V0
