"""Motion parameters (Section V): design, the spaces U and W, A_v / A_a / A_s, and the paper's
moving tetrahedron (with the corrected rotation parameters of docs/paper.md, slip 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from guidance import shapes
from guidance.analysis import rigid_body_fit
from guidance.graph import Graph, relative_positions, squared_errors
from guidance.laws import FirstOrderMotionLaw, Formation, MotionLaw
from guidance.motion import (
    MotionParameters,
    T_matrix,
    acceleration_matrix,
    control_matrix,
    design_motion,
    distance_from_space,
    distributed_acceleration_matrix,
    motion_matrix,
    predicted_speeds,
    predicted_velocities,
    rigid_velocity_field,
    rotation_space,
    translation_space,
    velocity_matrix,
)
from guidance.rigidity import henneberg_2d, rigidity_matrix, tetrahedral_insertion
from tests import reference as ref

Array = np.ndarray

SIDE = 25.0
H = SIDE * np.sqrt(2.0 / 3.0)  # the tetrahedron's height
S_V, S_W = 0.15, 0.25
MU_V = S_V * np.array([1.0, 1, 1, -3, -3, -3])
MU_TILDE_V = -S_V * np.ones(6)
MU_W_PRINTED = S_W * np.array([1.0, 1, 1, 0, 0, 0])  # eq. (mumot), for both mu_w and mu_tilde_w
MU_W = S_W * np.array([1.0, -1, -1, 0, 0, 0])  # in W for the printed B (docs/paper.md, slip 3)
MU_CORRECTED = np.array([0.40, -0.10, -0.10, -0.45, -0.45, -0.45])
MU_TILDE_CORRECTED = np.array([0.10, -0.40, -0.40, -0.15, -0.15, -0.15])
VELOCITY = np.array([0.0, 0.0, 0.45 * H])
OMEGA = np.array([0.0, 0.0, 0.25 * np.sqrt(3.0)])


def _cross2(w: float, v: Array) -> Array:
    """ω × v for ω = w e_z and v in the plane."""
    return w * np.stack([-v[:, 1], v[:, 0]], axis=1)


# --- the paper's tetrahedron: design, spaces, matrices ----------------------------------------


def test_corrected_parameters_are_the_sum_of_translation_and_rotation() -> None:
    np.testing.assert_allclose(MU_V + MU_W, MU_CORRECTED, atol=1e-15)
    np.testing.assert_allclose(MU_TILDE_V + MU_W, MU_TILDE_CORRECTED, atol=1e-15)


def test_design_motion_reproduces_the_corrected_parameters() -> None:
    tet = shapes.tetrahedron(SIDE)
    prm = design_motion(tet.points, tet.graph, VELOCITY, OMEGA)
    np.testing.assert_allclose(prm.mu, MU_CORRECTED, atol=1e-12)
    np.testing.assert_allclose(prm.mu_tilde, MU_TILDE_CORRECTED, atol=1e-12)
    # the opposite spin flips the rotation part only
    opposite = design_motion(tet.points, tet.graph, VELOCITY, -OMEGA)
    np.testing.assert_allclose(opposite.mu, MU_V - MU_W, atol=1e-12)
    np.testing.assert_allclose(opposite.mu_tilde, MU_TILDE_V - MU_W, atol=1e-12)
    # the pieces separately
    np.testing.assert_allclose(design_motion(tet.points, tet.graph, VELOCITY, np.zeros(3)).stacked(),
                               np.concatenate([MU_V, MU_TILDE_V]), atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(design_motion(tet.points, tet.graph, np.zeros(3), OMEGA).stacked(),
                               np.concatenate([MU_W, MU_W]), atol=1e-12)  # fmt: skip


def test_predicted_speeds_of_the_tetrahedron() -> None:
    tet = shapes.tetrahedron(SIDE)
    A_v = velocity_matrix(tet.graph, MotionParameters(MU_CORRECTED, MU_TILDE_CORRECTED))
    speeds = predicted_speeds(A_v, tet.points, tet.graph)
    assert 0.45 * H == pytest.approx(9.18559, abs=1e-5)
    assert np.hypot(0.45 * H, 6.25) == pytest.approx(11.11024, abs=1e-5)
    np.testing.assert_allclose(speeds, [11.11024, 11.11024, 11.11024, 9.18559], atol=1e-5)
    # agent 4's speed is 0.15 ||z4* + z5* + z6*|| (as the paper says); the base spins at ω r = 6.25
    z = relative_positions(tet.points, tet.graph)
    assert speeds[3] == pytest.approx(0.15 * np.linalg.norm(z[3] + z[4] + z[5]), rel=1e-12)
    v = predicted_velocities(A_v, tet.points, tet.graph)
    np.testing.assert_allclose(v, rigid_velocity_field(tet.points, VELOCITY, OMEGA), atol=1e-12)
    np.testing.assert_allclose(v, (ref.bar(A_v, 3) @ ref.z_of(tet.graph.B, tet.points)).reshape(4, 3), atol=1e-12)


def test_translation_and_rotation_spaces_of_the_tetrahedron() -> None:
    tet = shapes.tetrahedron(SIDE)
    U = translation_space(tet.points, tet.graph)
    W = rotation_space(tet.points, tet.graph)
    assert U.shape == (12, 3) and W.shape == (12, 3)
    np.testing.assert_allclose(U.T @ U, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(W.T @ W, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(U.T @ W, 0, atol=1e-12)
    translation = np.concatenate([MU_V, MU_TILDE_V])
    corrected = np.concatenate([MU_W, MU_W])
    printed = np.concatenate([MU_W_PRINTED, MU_W_PRINTED])
    assert distance_from_space(translation, U) < 1e-12
    assert distance_from_space(corrected, W) < 1e-12
    assert distance_from_space(corrected, U) == pytest.approx(np.linalg.norm(corrected))  # orthogonal to U
    # the printed rotation parameters are in neither space
    assert distance_from_space(printed, W) > 0.3 * np.linalg.norm(printed)
    assert distance_from_space(printed, U) > 0.3 * np.linalg.norm(printed)
    # ... they would be (up to the spin's sign) with edge 1 reversed, column 1 of eq. (Bex1) negated
    B = shapes.PAPER_TETRAHEDRON_B.copy()
    B[:, 0] *= -1
    W1 = rotation_space(tet.points, Graph.from_incidence(B))
    assert distance_from_space(printed, W1) < 1e-12


def test_T_uses_the_absolute_value_of_S2() -> None:
    """(A_v z*) stacked = T [mu; mu_tilde] with T = [S̄1 D_z*, |S̄2| D_z*]; with the literal S2 of
    eq. (T) the paper's translation parameters would not translate (docs/paper.md, slip 3)."""
    tet = shapes.tetrahedron(SIDE)
    B = tet.graph.B
    z = ref.z_of(B, tet.points)
    S1, S2 = ref.split_incidence(B)
    Dz = ref.D(z, 3)
    T = T_matrix(relative_positions(tet.points, tet.graph), tet.graph)
    np.testing.assert_allclose(T, np.hstack([ref.bar(S1, 3) @ Dz, ref.bar(np.abs(S2), 3) @ Dz]), atol=1e-12)
    rng = np.random.default_rng(0)
    mu, mu_tilde = rng.normal(size=6), rng.normal(size=6)
    A = ref.motion_matrix(B, mu, mu_tilde)
    np.testing.assert_allclose(T @ np.concatenate([mu, mu_tilde]), ref.bar(A, 3) @ z, atol=1e-12)
    translation = np.concatenate([MU_V, MU_TILDE_V])
    # |S2|: a uniform velocity field (B̄ᵀ T x = 0, all z constant); literal S2: not
    np.testing.assert_allclose(ref.bar(B, 3).T @ T @ translation, 0, atol=1e-12)
    literal = np.hstack([ref.bar(S1, 3) @ Dz, ref.bar(S2, 3) @ Dz])
    assert np.abs(ref.bar(B, 3).T @ literal @ translation).max() > 1.0


def test_distributed_acceleration_matrix_of_the_tetrahedron() -> None:
    tet = shapes.tetrahedron(SIDE)
    g = tet.graph
    A_v = velocity_matrix(g, MotionParameters(MU_CORRECTED, MU_TILDE_CORRECTED))
    np.testing.assert_array_equal(A_v, ref.motion_matrix(g.B, MU_CORRECTED, MU_TILDE_CORRECTED))
    A_a = acceleration_matrix(g, A_v)
    np.testing.assert_allclose(A_a, ref.acceleration_matrix(g.B, A_v), atol=1e-15)
    A_s, exact = distributed_acceleration_matrix(g, A_a, tet.points)
    assert exact
    expected = S_W**2 * np.array(
        [[1, 0, 1, 0, 0, 0], [-1, -1, 0, 0, 0, 0], [0, 1, -1, 0, 0, 0], [0, 0, 0, 0, 0, 0]], dtype=float
    )
    np.testing.assert_allclose(A_s, expected, atol=1e-12)
    np.testing.assert_allclose(A_s @ g.B.T, A_a @ g.B.T, atol=1e-12)  # identical dynamics for every p
    assert np.abs(A_a[g.B == 0]).max() > 1e-3  # while A_a itself is not distributed
    np.testing.assert_array_equal(A_s[g.B == 0], 0)
    A_ref, exact_ref = ref.distributed_acceleration_matrix(g.B, A_a, relative_positions(tet.points, g))
    assert exact_ref
    np.testing.assert_allclose(A_s, A_ref, atol=1e-12)
    # purely centripetal at the desired shape: a_i = ω × (ω × (p_i - p_c)), zero for agent 4
    r = tet.points - tet.points.mean(axis=0)
    np.testing.assert_allclose(A_s @ relative_positions(tet.points, g), np.cross(OMEGA, np.cross(OMEGA, r)), atol=1e-12)
    # the laws use them
    f = Formation(g, tet.points, np.zeros(6))
    prm = MotionParameters(MU_CORRECTED, MU_TILDE_CORRECTED)
    dist, full = MotionLaw(f, params=prm), MotionLaw(f, params=prm, acceleration_term="full")
    np.testing.assert_allclose(dist.A_a, expected, atol=1e-12)
    np.testing.assert_allclose(full.A_a, A_a, atol=1e-15)
    np.testing.assert_allclose(dist.A, control_matrix(A_v, expected, 1.0), atol=1e-12)
    np.testing.assert_allclose(control_matrix(A_v, A_a, 2.5), 2.5 * A_v + A_a, atol=1e-15)


@pytest.mark.parametrize("name", ["hexagon", "hexagon-reversed", "square"])
def test_distributed_fallback_for_non_complete_graphs(name: str) -> None:
    """No exact sparse equivalent: per agent, coefficients on its own edges that give A_a z* at z*."""
    if name == "square":
        s = shapes.square(10.0)
        pts, g, vel, w = s.points, s.graph, np.array([1.0, 0.5]), 0.2
    else:
        s = shapes.paper_hexagon(50)
        pts, g, vel, w = s.points, (s.graph if name == "hexagon" else s.graph.reversed()), np.array([2.0, 1.0]), 0.05
    prm = design_motion(pts, g, vel, w)
    A_v = velocity_matrix(g, prm)
    A_a = acceleration_matrix(g, A_v)
    A_s, exact = distributed_acceleration_matrix(g, A_a, pts)
    assert not exact
    z_star = relative_positions(pts, g)
    np.testing.assert_array_equal(A_s[g.B == 0], 0)
    np.testing.assert_allclose(A_s @ z_star, A_a @ z_star, atol=1e-12)
    # that is the body-frame acceleration of the rigid motion: ω × v*_i
    np.testing.assert_allclose(A_a @ z_star, _cross2(w, predicted_velocities(A_v, pts, g)), atol=1e-12)
    A_ref, exact_ref = ref.distributed_acceleration_matrix(g.B, A_a, z_star)
    assert not exact_ref
    np.testing.assert_allclose(A_s, A_ref, atol=1e-12)
    # ... but not the same matrix off the desired shape
    assert np.abs((A_s - A_a) @ g.B.T).max() > 1e-4
    assert not MotionLaw(Formation(g, pts, np.zeros(g.num_edges)), params=prm).exact_distributed


def test_motion_matrix_places_the_parameters() -> None:
    g = Graph.from_incidence(shapes.PAPER_HEXAGON_B)
    rng = np.random.default_rng(2)
    mu, mu_tilde = rng.normal(size=9), rng.normal(size=9)
    A = motion_matrix(g, MotionParameters(mu, mu_tilde))
    np.testing.assert_array_equal(A, ref.motion_matrix(g.B, mu, mu_tilde))
    np.testing.assert_array_equal((A != 0), (g.B != 0))


def test_design_motion_rejects_impossible_motions() -> None:
    """Two agents on one edge can only move along it (and the centroid stays between them)."""
    p = np.array([[0.0, 0.0], [2.0, 0.0]])
    g = Graph.from_edges([(0, 1)], 2)
    prm = design_motion(p, g, np.array([1.0, 0.0]), 0.0)  # along the edge: fine
    np.testing.assert_allclose(predicted_velocities(velocity_matrix(g, prm), p, g), [[1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match="cannot be produced"):
        design_motion(p, g, np.array([0.0, 1.0]), 0.0)
    with pytest.raises(ValueError):
        design_motion(p, g, np.zeros(2), 0.3)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([2, 3]), st.integers(3, 12), st.integers(0, 2**32 - 1))
def test_design_motion_on_random_frameworks(m: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    p, g = henneberg_2d(n, rng, side=3.0) if m == 2 else tetrahedral_insertion(max(n, 4), rng, side=3.0)
    vel = rng.normal(size=m)
    w: float | Array = float(rng.normal()) if m == 2 else rng.normal(size=3)
    prm = design_motion(p, g, vel, w)
    A_v = velocity_matrix(g, prm)
    v_star = predicted_velocities(A_v, p, g)
    np.testing.assert_allclose(v_star, rigid_velocity_field(p, vel, w), atol=1e-9)
    # a rigid motion: no edge changes length, R(z*) v* = 0
    np.testing.assert_allclose(rigidity_matrix(p, g) @ v_star.ravel(), 0, atol=1e-8)
    # least norm: orthogonal to the kernel of T
    T = T_matrix(relative_positions(p, g), g)
    null = np.linalg.svd(T)[2][np.linalg.matrix_rank(T) :]
    np.testing.assert_allclose(null @ prm.stacked(), 0, atol=1e-9)
    # the spaces of eq. (U) and (W): m translations, m(m-1)/2 rotations, orthogonal
    U, W = translation_space(p, g), rotation_space(p, g)
    assert U.shape[1] == m and W.shape[1] == m * (m - 1) // 2
    np.testing.assert_allclose(U.T @ W, 0, atol=1e-10)
    # translation parameters lie in U; rotation parameters in U ⊕ W
    prm_v = design_motion(p, g, vel, 0.0 if m == 2 else np.zeros(3)).stacked()
    prm_w = design_motion(p, g, np.zeros(m), w).stacked()
    assert distance_from_space(prm_v, U) <= 1e-9 * np.linalg.norm(prm_v)
    assert distance_from_space(prm_w, np.hstack([U, W])) <= 1e-9 * np.linalg.norm(prm_w)
    # every element of U translates the shape, every element of W moves it rigidly
    for x in U.T:
        field = (T @ x).reshape(-1, m)
        np.testing.assert_allclose(field, np.broadcast_to(field[0], field.shape), atol=1e-10)
    for x in W.T:
        np.testing.assert_allclose(rigidity_matrix(p, g) @ (T @ x), 0, atol=1e-8)
        assert rigid_body_fit(p, (T @ x).reshape(-1, m)).residual < 1e-9


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([2, 3]), st.integers(3, 10), st.integers(0, 2**32 - 1), st.sampled_from(["distributed", "full"]))
def test_motion_law_at_the_desired_motion(m: int, n: int, seed: int, term: str) -> None:
    """At z = Q z*, v = Q v* (any orientation Q): u = Q (ω × v*), the acceleration of the rigid motion
    (eq. uAa), with either acceleration term; the first-order law outputs Q v*."""
    rng = np.random.default_rng(seed)
    p, g = henneberg_2d(n, rng, side=2.0) if m == 2 else tetrahedral_insertion(max(n, 4), rng, side=2.0)
    vel = rng.normal(size=m)
    w: float | Array = float(rng.normal()) if m == 2 else rng.normal(size=3)
    prm = design_motion(p, g, vel, w)
    f = Formation(g, p, np.zeros(g.num_edges))
    law = MotionLaw(f, params=prm, acceleration_term=term, c1=float(rng.uniform(0.5, 2)), c2=float(rng.uniform(0.5, 2)))
    Q = np.linalg.qr(rng.normal(size=(m, m)))[0]
    v_star = rigid_velocity_field(p, vel, w)
    accel = _cross2(float(w), v_star) if m == 2 else np.cross(w, v_star)
    shift = rng.normal(size=m) * 10
    u, _ = law.rates(p @ Q.T + shift, v_star @ Q.T, np.zeros(0))
    scale = float(np.abs(accel).max())
    # Q may be a reflection: the law is equivariant under all of O(m)
    np.testing.assert_allclose(u, accel @ Q.T, atol=1e-9 * max(1.0, scale))
    assert law.lyapunov(p @ Q.T + shift, v_star @ Q.T, np.zeros(0)) == pytest.approx(0.0, abs=1e-18)
    first, _ = FirstOrderMotionLaw(f, params=prm).rates(p @ Q.T + shift, np.zeros_like(p), np.zeros(0))
    np.testing.assert_allclose(first, v_star @ Q.T, atol=1e-9)


# --- the paper's moving tetrahedron ------------------------------------------------------------


def _simulate_tetrahedron(params: MotionParameters, term: str, seed: int, t_end: float = 100.0) -> tuple[Array, Array]:
    tet = shapes.tetrahedron(SIDE)
    law = MotionLaw(Formation(tet.graph, tet.points, np.zeros(6)), params=params, acceleration_term=term)
    rng = np.random.default_rng(seed)
    p0 = rng.uniform(0, 50, (4, 3))
    d = rng.normal(size=(4, 3))
    v0 = d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0, 2, (4, 1))
    x = ref.dop853(ref.closed_loop(law, 4, 3), np.concatenate([p0.ravel(), v0.ravel()]), t_end)[-1]
    return x[:12].reshape(4, 3), x[12:].reshape(4, 3)


@pytest.mark.parametrize(
    ("term", "seed"),
    [("distributed", 0), ("full", 0), ("distributed", 1)],  # seed 0 settles on the mirror image, 1 does not
)
def test_moving_tetrahedron_corrected_parameters(term: str, seed: int) -> None:
    """Theorem rec, the paper's experiment with mu, mu_tilde in U ⊕ W: c1 = c2 = 1, p(0) in [0, 50]³."""
    _check_corrected_motion(*_simulate_tetrahedron(MotionParameters(MU_CORRECTED, MU_TILDE_CORRECTED), term, seed))


@pytest.mark.slow
@pytest.mark.parametrize("term", ["distributed", "full"])
@pytest.mark.parametrize("seed", [2, 3, 4, 5])
def test_moving_tetrahedron_more_seeds(term: str, seed: int) -> None:
    _check_corrected_motion(*_simulate_tetrahedron(MotionParameters(MU_CORRECTED, MU_TILDE_CORRECTED), term, seed))


def _check_corrected_motion(p: Array, v: Array) -> None:
    g = shapes.tetrahedron(SIDE).graph
    np.testing.assert_allclose(np.linalg.norm(relative_positions(p, g), axis=1), SIDE, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), [11.110, 11.110, 11.110, 9.186], atol=1e-3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), [11.11024, 11.11024, 11.11024, 9.18559], atol=1e-5)
    fit = rigid_body_fit(p, v)
    assert fit.residual < 1e-6
    assert np.linalg.norm(fit.centroid_velocity) == pytest.approx(9.186, abs=1e-3)
    assert np.linalg.norm(fit.angular_velocity) == pytest.approx(0.433, abs=1e-3)
    # ω and v_c point along the tetrahedron's axis, from the base to agent 4, so the top agent only
    # translates. From p(0) at random the gradient term may settle on the mirror image (same
    # distances, in D but not in Z): the body-frame design then spins the other way round
    axis = p[3] - p[:3].mean(axis=0)
    axis /= np.linalg.norm(axis)
    pts = shapes.tetrahedron(SIDE).points
    chirality = np.sign(np.linalg.det(p[1:] - p[0]) * np.linalg.det(pts[1:] - pts[0]))
    np.testing.assert_allclose(fit.angular_velocity, chirality * 0.25 * np.sqrt(3) * axis, atol=1e-6)
    np.testing.assert_allclose(fit.centroid_velocity, 0.45 * H * axis, atol=1e-5)
    np.testing.assert_allclose(v[3], 0.45 * H * axis, atol=1e-5)


@pytest.mark.parametrize("term", ["distributed", pytest.param("full", marks=pytest.mark.slow)])
def test_moving_tetrahedron_printed_parameters_distort(term: str) -> None:
    """eq. (mumot) as printed: the rotation parameters are outside W; the shape is distorted
    (e up to 0.17) and the speeds are 7.73, 13.09, 10.70, 8.26 (docs/paper.md, slip 3): still a rigid motion."""
    params = MotionParameters(MU_V + MU_W_PRINTED, MU_TILDE_V + MU_W_PRINTED)
    p, v = _simulate_tetrahedron(params, term, seed=0)
    g = shapes.tetrahedron(SIDE).graph
    e = squared_errors(relative_positions(p, g), np.full(6, SIDE**2))
    assert np.abs(e).max() == pytest.approx(0.166, abs=5e-3)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), [7.73, 13.09, 10.70, 8.26], atol=1e-2)
    assert rigid_body_fit(p, v).residual < 1e-6
    # not what A_v z* predicts for these parameters
    A_v = velocity_matrix(g, params)
    assert np.abs(predicted_speeds(A_v, shapes.tetrahedron(SIDE).points, g) - np.linalg.norm(v, axis=1)).max() > 1


@pytest.mark.parametrize("term", ["distributed", "full"])
def test_motion_on_a_non_complete_graph(term: str) -> None:
    """The square with a diagonal: the per-agent fallback still reaches the designed motion."""
    s = shapes.square(10.0)
    vel, w = np.array([1.0, 0.5]), 0.2
    prm = design_motion(s.points, s.graph, vel, w)
    law = MotionLaw(Formation(s.graph, s.points, np.zeros(5)), params=prm, acceleration_term=term)
    assert law.exact_distributed is (term == "full")
    rng = np.random.default_rng(0)
    x0 = np.concatenate([(s.points + rng.normal(0, 0.5, (4, 2))).ravel(), rng.normal(0, 0.2, 8)])
    x = ref.dop853(ref.closed_loop(law, 4, 2), x0, 100.0)[-1]
    p, v = x[:8].reshape(4, 2), x[8:].reshape(4, 2)
    np.testing.assert_allclose(np.linalg.norm(relative_positions(p, s.graph), axis=1),
                               np.linalg.norm(relative_positions(s.points, s.graph), axis=1), atol=1e-6)  # fmt: skip
    pred = predicted_speeds(velocity_matrix(s.graph, prm), s.points, s.graph)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), pred, atol=1e-6)
    fit = rigid_body_fit(p, v)
    assert float(fit.angular_velocity) == pytest.approx(w, abs=1e-8)
    assert np.linalg.norm(fit.centroid_velocity) == pytest.approx(np.linalg.norm(vel), abs=1e-8)


def test_first_order_motion_law_reaches_the_designed_motion() -> None:
    """[MaJaCa15]: p' = -c2 B̄ D_z e + Ā_v z on a small tetrahedron."""
    tet = shapes.tetrahedron(3.0)
    vel, w = np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.3])
    prm = design_motion(tet.points, tet.graph, vel, w)
    law = FirstOrderMotionLaw(Formation(tet.graph, tet.points, np.zeros(6)), params=prm)
    rng = np.random.default_rng(1)
    x = ref.dop853(ref.closed_loop(law, 4, 3), (tet.points + rng.normal(0, 0.2, (4, 3))).ravel(), 30.0)[-1]
    p = x.reshape(4, 3)
    e = squared_errors(relative_positions(p, tet.graph), np.full(6, 9.0))
    assert np.abs(e).max() < 1e-8
    v, _ = law.rates(p, np.zeros_like(p), np.zeros(0))
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), predicted_speeds(law.A_v, tet.points, tet.graph), atol=1e-8)
