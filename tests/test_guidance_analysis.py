"""Analysis: rigid-body fits, Theorem est's error bound (and the star Proposition), Assumption 1."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from guidance import shapes
from guidance.analysis import (
    assumption1_matrix,
    check_assumption1,
    estimator_error_bound,
    formation_errors,
    rigid_body_fit,
)
from guidance.graph import Graph, relative_positions, squared_errors
from guidance.laws import Formation, VelocityEstimatorLaw
from guidance.rigidity import check_rigidity, henneberg_2d, tetrahedral_insertion
from tests import reference as ref

Array = np.ndarray


# --- rigid-body fits ---------------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([2, 3]), st.integers(3, 20), st.integers(0, 2**32 - 1))
def test_rigid_body_fit_recovers_a_rigid_motion(m: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, m)) * rng.uniform(0.1, 100) + rng.normal(size=m) * 100
    vc = rng.normal(size=m) * 5
    r = p - p.mean(axis=0)
    if m == 2:
        w = float(rng.normal())
        v = vc + w * np.stack([-r[:, 1], r[:, 0]], axis=1)
    else:
        w3 = rng.normal(size=3)
        v = vc + np.cross(w3, r)
    fit = rigid_body_fit(p, v)
    np.testing.assert_allclose(fit.centroid_velocity, vc, atol=1e-9 * max(1.0, float(np.abs(v).max())))
    if m == 2:
        assert np.shape(fit.angular_velocity) == ()
        assert float(fit.angular_velocity) == pytest.approx(w, rel=1e-9, abs=1e-12)
    else:
        assert fit.angular_velocity.shape == (3,)
        np.testing.assert_allclose(fit.angular_velocity, w3, rtol=1e-8, atol=1e-10)
    assert fit.residual <= 1e-9 * max(1.0, float(np.abs(v).max()))


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([2, 3]), st.integers(3, 12), st.integers(0, 2**32 - 1))
def test_rigid_body_fit_is_the_least_squares_fit(m: int, n: int, seed: int) -> None:
    """Any velocity field: the fit equals the stacked linear least squares, residual its RMS."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, m)) * 3
    v = rng.normal(size=(n, m))
    fit = rigid_body_fit(p, v)
    vc, w, rms = ref.rigid_fit(p, v)
    np.testing.assert_allclose(fit.centroid_velocity, vc, atol=1e-10)
    np.testing.assert_allclose(fit.angular_velocity, w, atol=1e-9)
    assert fit.residual == pytest.approx(rms, rel=1e-9)
    assert fit.residual > 0
    # frame independence: translating the points changes nothing; an orthogonal Q rotates v_c and
    # ω (a pseudo-vector in 3D: det Q Q ω; in 2D det Q ω)
    Q = np.linalg.qr(rng.normal(size=(m, m)))[0]
    moved = rigid_body_fit(p @ Q.T + rng.normal(size=m) * 50, v @ Q.T)
    np.testing.assert_allclose(moved.centroid_velocity, Q @ vc, atol=1e-9)
    det = np.linalg.det(Q)
    np.testing.assert_allclose(moved.angular_velocity, det * (Q @ w if m == 3 else w), atol=1e-8)
    assert moved.residual == pytest.approx(fit.residual, rel=1e-8)


def test_rigid_body_fit_collinear_3d() -> None:
    """Points on a line: the spin about the line is undetermined; the fit still reproduces v."""
    p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [4, 0, 0]])
    w = np.array([0.0, 0.3, -0.2])
    v = np.array([1.0, 2.0, 3.0]) + np.cross(w, p - p.mean(axis=0))
    fit = rigid_body_fit(p, v)
    assert fit.residual < 1e-12
    np.testing.assert_allclose(fit.angular_velocity, w, atol=1e-12)  # least norm: no spin about x


# --- Theorem est's bound -----------------------------------------------------------------------


def test_estimator_error_bound_closed_form() -> None:
    mu = np.array([1.0, -2.0, 0.5])
    mu_hat0 = np.array([0.0, 1.0, 0.5])
    v0 = np.array([[0.3, 0.4], [0.0, 1.0]])
    e0 = np.array([2.0, 0.0, -1.0])
    # 2 ||mu - mu_hat0||² + 2 ||v0||² + ||e0||² = 2·10 + 2·1.25 + 5 = 27.5
    assert estimator_error_bound(mu, mu_hat0, v0, e0) == pytest.approx(np.sqrt(27.5), rel=1e-15)
    # with c2: the velocity term is 2/c2 ||v0||²
    assert estimator_error_bound(mu, mu_hat0, v0, e0, c2=4.0) == pytest.approx(np.sqrt(20 + 0.625 + 5), rel=1e-15)
    # at rest with exact estimates it is ||e(0)||
    assert estimator_error_bound(mu, mu, 0 * v0, e0) == pytest.approx(np.sqrt(5.0))


@pytest.mark.parametrize(("m", "c1", "c2"), [(2, 1.0, 1.0), (2, 0.4, 2.5), (3, 2.0, 0.5)])
def test_estimator_error_bound_holds_along_trajectories(m: int, c1: float, c2: float) -> None:
    """||e(t)|| ≤ bound for all t, for any graph (here random minimally rigid ones) and gains."""
    rng = np.random.default_rng(int(10 * c1 + c2))
    shape, g = henneberg_2d(6, rng, side=2.0) if m == 2 else tetrahedral_insertion(5, rng, side=2.0)
    mu = rng.normal(0, 0.5, g.num_edges)
    law = VelocityEstimatorLaw(Formation(g, shape, mu), c1=c1, c2=c2)
    p0 = shape + rng.normal(0, 0.3, shape.shape)
    v0 = rng.normal(0, 0.5, shape.shape)
    mu_hat0 = rng.normal(0, 0.5, g.num_edges)
    e0 = squared_errors(relative_positions(p0, g), law.formation.d2_head)
    bound = estimator_error_bound(mu, mu_hat0, v0, e0, c2=c2)
    xs = ref.rk4(ref.closed_loop(law, g.n, m), np.concatenate([p0.ravel(), v0.ravel(), mu_hat0]), 1e-3, 3000)
    n = g.n
    norms = np.array(
        [
            np.linalg.norm(squared_errors(relative_positions(x[: n * m].reshape(n, m), g), law.formation.d2_head))
            for x in xs
        ]
    )
    assert norms.max() <= bound
    assert norms.max() > 0.3 * bound  # and it is not vacuous here


# --- the star topology (Proposition star) ------------------------------------------------------


def _star() -> tuple[Array, Graph]:
    """Triangle 1-2-3 with the acyclic B of eq. (Bt), plus agents 4 and 5 linked to 2 and 3, with
    2 and 3 the tails (estimating agents) of the new links."""
    tri = Graph.from_incidence(shapes.PAPER_TRIANGLE_ACYCLIC_B)
    edges = [*tri.edges, (1, 3), (2, 3), (1, 4), (2, 4)]
    g = Graph.from_edges(edges, 5)
    pts = np.array([[5.0, 8.0], [0.0, 0.0], [10.0, 0.0], [4.0, -7.0], [7.0, -11.0]])
    return pts, g


def test_star_topology_is_minimally_rigid() -> None:
    pts, g = _star()
    assert check_rigidity(pts, g).minimally_rigid
    assert g.edge_names() == ["2-1", "2-3", "3-1", "2-4", "3-4", "2-5", "3-5"]
    np.testing.assert_array_equal(g.S1[[0, 3, 4]], 0)  # 1, 4 and 5 estimate nothing


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_star_proposition(seed: int) -> None:
    """Theorem est on the star: every error but e_2 (edge 2-3) vanishes, |e_2(t)| ≤ the bound."""
    pts, g = _star()
    rng = np.random.default_rng(seed)
    mu = rng.uniform(-1, 1, 7)
    law = VelocityEstimatorLaw(Formation(g, pts, mu))
    p0 = pts + rng.normal(0, 0.3, pts.shape)
    v0 = rng.normal(0, 0.1, pts.shape)
    e0 = squared_errors(relative_positions(p0, g), law.formation.d2_head)
    bound = estimator_error_bound(mu, np.zeros(7), v0, e0)
    t = np.linspace(0, 100, 4001)
    xs = ref.dop853(ref.closed_loop(law, 5, 2), np.concatenate([p0.ravel(), v0.ravel(), np.zeros(7)]), 100.0, t_eval=t)
    E = np.array([squared_errors(relative_positions(x[:10].reshape(5, 2), g), law.formation.d2_head) for x in xs])
    assert np.abs(E[:, 1]).max() <= bound
    assert np.linalg.norm(E, axis=1).max() <= bound
    np.testing.assert_allclose(E[-1, [0, 2, 3, 4, 5, 6]], 0, atol=1e-7)
    assert abs(E[-1, 1]) > 1e-3  # e_2 does not vanish in general ...
    assert abs(E[-1, 1] - E[-200, 1]) < 1e-7  # ... but settles
    assert np.abs(xs[-1][10:20]).max() < 1e-7  # at rest


# --- Assumption 1 ------------------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(st.floats(0.05, 50.0), st.floats(0.1, 5.0), st.floats(0.1, 5.0), st.floats(-np.pi, np.pi))
def test_assumption1_two_agents_closed_form(d: float, c1: float, c2: float, angle: float) -> None:
    """One edge: the head's motion along z and e obey λ² + c1 λ + 2 c2 d² = 0, the rest decays at -c1."""
    p = np.array([[0.0, 0.0], [d * np.cos(angle), d * np.sin(angle)]])
    g = Graph.from_edges([(0, 1)], 2)
    roots = np.roots([1.0, c1, 2 * c2 * d * d])
    expected = max(float(roots.real.max()), -c1)
    result = check_assumption1(p, g, c1, c2)
    assert result.max_real_eigenvalue == pytest.approx(expected, rel=1e-7, abs=1e-9)
    assert result.hurwitz
    lam = np.linalg.eigvals(assumption1_matrix(p, g, c1, c2))
    assert np.sum(np.isclose(lam, -c1, atol=1e-7)) >= 3


@pytest.mark.parametrize(
    "name", ["hexagon", "hexagon-reversed", "tetrahedron", "triangle-acyclic", "triangle-cyclic", "random"]
)
def test_assumption1_matrix_is_the_papers(name: str) -> None:
    rng = np.random.default_rng(0)
    if name.startswith("hexagon"):
        s = shapes.paper_hexagon(50)
        pts, g = s.points, s.graph if name == "hexagon" else s.graph.reversed()
    elif name == "tetrahedron":
        s = shapes.tetrahedron(70)
        pts, g = s.points, s.graph
    elif name.startswith("triangle"):
        B = shapes.PAPER_TRIANGLE_ACYCLIC_B if name.endswith("acyclic") else shapes.PAPER_TRIANGLE_CYCLIC_B
        pts, g = shapes.regular_polygon(3, 2.0).points, Graph.from_incidence(B)
    else:
        pts, g = tetrahedral_insertion(6, rng)
    c1, c2 = 0.7, 1.9
    np.testing.assert_allclose(assumption1_matrix(pts, g, c1, c2), ref.assumption1_F(g.B, pts, c1, c2), atol=1e-12)


def test_assumption1_paper_hexagon() -> None:
    """docs/paper.md, slip 2: the printed hexagon has an eigenvalue at 0 (kernel on edges 3-5, 2-5, 4-5); the
    reversed one (every edge's other end estimates) is Hurwitz with -0.5."""
    s = shapes.paper_hexagon(50)
    printed = check_assumption1(s.points, s.graph)
    assert not printed.hurwitz
    assert abs(printed.max_real_eigenvalue) < 1e-9
    F = assumption1_matrix(s.points, s.graph)
    null = np.linalg.svd(F)[2][-1]
    assert np.linalg.norm(F @ null) < 1e-9
    np.testing.assert_allclose(null[:12], 0, atol=1e-9)  # a direction in e only ...
    assert set(np.flatnonzero(np.abs(null[12:]) > 1e-6)) == {4, 5, 6}  # ... on edges 5, 6, 7
    reversed_ = check_assumption1(s.points, s.graph.reversed())
    assert reversed_.hurwitz
    assert reversed_.max_real_eigenvalue == pytest.approx(-0.5, abs=1e-9)


def test_assumption1_triangles_and_tetrahedron() -> None:
    tri = shapes.regular_polygon(3, 2.0).points
    acyclic = check_assumption1(tri, Graph.from_incidence(shapes.PAPER_TRIANGLE_ACYCLIC_B))
    assert acyclic.hurwitz and acyclic.max_real_eigenvalue == pytest.approx(-0.5, abs=1e-9)
    cyclic = check_assumption1(tri, Graph.from_incidence(shapes.PAPER_TRIANGLE_CYCLIC_B))
    assert not cyclic.hurwitz and cyclic.max_real_eigenvalue > 0.1  # a directed cycle: unstable
    tet = shapes.tetrahedron(70)
    assert check_assumption1(tet.points, tet.graph).hurwitz


@pytest.mark.parametrize("m", [2, 3])
def test_assumption1_fails_when_an_agent_heads_more_than_m_edges(m: int) -> None:
    """An agent heading m + 1 edges cannot serve all their errors with its m-dimensional velocity:
    any e in the kernel of S̄2 D_z* gives F [0; e] = 0."""
    rng = np.random.default_rng(m)
    n = m + 2
    pts = rng.normal(size=(n, m))
    hub = 0
    edges = [(j, hub) for j in range(1, m + 2)]  # hub heads m + 1 edges
    others = [(i, j) for i in range(1, n) for j in range(i + 1, n)]
    g = Graph.from_edges(edges + others[: (2 * n - 3 if m == 2 else 3 * n - 6) - len(edges)], n)
    assert check_rigidity(pts, g).minimally_rigid
    F = ref.assumption1_F(g.B, pts)
    _, S2 = ref.split_incidence(g.B)
    K = np.linalg.svd(ref.bar(S2, m) @ ref.D(ref.z_of(g.B, pts), m))[2][-1]  # rank-deficient in the hub block
    x = np.concatenate([np.zeros(n * m), K])
    assert np.linalg.norm(F @ x) < 1e-10
    result = check_assumption1(pts, g)
    assert not result.hurwitz and abs(result.max_real_eigenvalue) < 1e-9


def test_formation_errors() -> None:
    s = shapes.tetrahedron(70)
    rng = np.random.default_rng(0)
    p = s.points + rng.normal(size=(4, 3))
    d2 = np.full(6, 4900.0)
    np.testing.assert_allclose(formation_errors(p, s.graph, d2), ref.errors(ref.z_of(s.graph.B, p), d2, 3), atol=1e-9)
