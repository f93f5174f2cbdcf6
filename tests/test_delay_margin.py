"""Delay margins: the closed form, the crossing search, delayed simulations and the summary key."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import testbed
from guidance import shapes
from guidance.analysis import delay_margin
from guidance.delay import (
    delayed_linearisation,
    general_delay_margin,
    gradient_delay_margin,
    gradient_laplacian,
    second_order_mode_margin,
)
from guidance.graph import FloatArray
from guidance.laws import Formation, GradientLaw, MotionLaw
from guidance.motion import design_motion
from testbed.assemble.build import build
from testbed.assemble.expectations import skeleton_of

SHAPES = {"triangle": shapes.triangle(4.0), "tetrahedron": shapes.tetrahedron(2.0),
          "hexagon": shapes.paper_hexagon(1.5)}


def _shape(name: str) -> tuple[FloatArray, shapes.Graph]:
    s = SHAPES[name]
    return s.centred(), s.graph


def _rotation(m: int, seed: int) -> FloatArray:
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(m, m)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def simulate_delayed(rhs: Callable[[FloatArray, FloatArray], FloatArray], x0: FloatArray, tau: float,
                     duration: float, steps_per_tau: int = 40) -> FloatArray:
    """Slow reference: RK4 on x' = rhs(x(t), x(t - tau)), constant history x0, delayed values
    interpolated linearly at the half steps. Returns the states at every step (K, N)."""
    h = tau / steps_per_tau
    K = round(duration / h)
    xs = np.empty((K + 1, x0.size))
    xs[0] = x0

    def past(j: float) -> FloatArray:  # x at step index j (may be fractional, may be negative)
        if j <= 0:
            return x0
        lo = int(np.floor(j))
        frac = j - lo
        return xs[lo] if frac == 0 else (1 - frac) * xs[lo] + frac * xs[lo + 1]

    for k in range(K):
        x = xs[k]
        d0, dm, d1 = past(k - steps_per_tau), past(k + 0.5 - steps_per_tau), past(k + 1 - steps_per_tau)
        k1 = rhs(x, d0)
        k2 = rhs(x + 0.5 * h * k1, dm)
        k3 = rhs(x + 0.5 * h * k2, dm)
        k4 = rhs(x + h * k3, d1)
        xs[k + 1] = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return xs


def _stiffest(p: FloatArray, g: shapes.Graph) -> FloatArray:
    """The unit eigenvector of L = 2 Rᵀ R with the largest eigenvalue, (n·m,)."""
    out: FloatArray = np.linalg.eigh(gradient_laplacian(p, g))[1][:, -1]
    return out


def _growth(series: FloatArray) -> float:
    """log of the last fifth's peak over the first twentieth's: < 0 decaying, > 0 growing."""
    K = len(series)
    return float(np.log(np.max(series[-K // 5:]) / np.max(series[: K // 20])))


@pytest.mark.parametrize("name", list(SHAPES))
@pytest.mark.parametrize(("c1", "c2"), [(2.0, 0.3)])
def test_closed_form_matches_the_crossing_search(name: str, c1: float, c2: float) -> None:
    p, g = _shape(name)
    for order in (1, 2):
        closed = gradient_delay_margin(p, g, c1, c2, order=order)
        general = general_delay_margin(delayed_linearisation(p, g, c1, c2, order=order))
        assert general.margin == pytest.approx(closed.margin, rel=1e-8)
        assert general.frequency == pytest.approx(closed.frequency, rel=1e-8)
        assert general.zero_modes == closed.zero_modes == (3 if p.shape[1] == 2 else 6)


def test_single_mode_closed_form_solves_the_characteristic_equation() -> None:
    for c1, k in [(1.0, 1.0), (0.3, 50.0), (4.0, 0.2)]:
        tau, w = second_order_mode_margin(c1, k)
        s = 1j * w
        assert abs(s * s + c1 * s + k * np.exp(-s * tau)) < 1e-9 * (w * w + k)


def test_margin_scales_with_the_gains_and_the_shape() -> None:
    p, g = _shape("tetrahedron")
    base = gradient_delay_margin(p, g, 1.0, 1.0).margin
    for a in (0.5, 3.0):
        # time scaled by 1/a: c1 -> a c1, c2 -> a² c2 gives tau -> tau / a
        assert gradient_delay_margin(p, g, a, a * a).margin == pytest.approx(base / a, rel=1e-12)
        # L grows with side²: a shape scaled by a with c2 / a² is the same system
        assert gradient_delay_margin(a * p, g, 1.0, 1.0 / a**2).margin == pytest.approx(base, rel=1e-12)
    # the same time scaling with the estimator's gain: kappa -> a kappa
    lin = delayed_linearisation(p, g, 3.0, 9.0, estimator="gain", kappa=3.0)
    ref = general_delay_margin(delayed_linearisation(p, g, 1.0, 1.0, estimator="gain")).margin
    assert general_delay_margin(lin).margin == pytest.approx(ref / 3.0, rel=1e-7)
    # first order: tau = pi / (2 c2 lambda_max), inversely proportional to c2
    assert gradient_delay_margin(p, g, 1.0, 4.0, order=1).margin == pytest.approx(
        gradient_delay_margin(p, g, 1.0, 1.0, order=1).margin / 4, rel=1e-12)


@pytest.mark.parametrize("name", ["triangle", "tetrahedron"])
def test_margin_is_invariant_under_rotation_and_translation(name: str) -> None:
    p, g = _shape(name)
    m = p.shape[1]
    q = p @ _rotation(m, 3).T + np.arange(1, m + 1) * 7.0
    for est in (("gain",) if m == 2 else ("velocity",)):
        a = general_delay_margin(delayed_linearisation(p, g, 1.5, 0.7, estimator=est))
        b = general_delay_margin(delayed_linearisation(q, g, 1.5, 0.7, estimator=est))
        assert b.margin == pytest.approx(a.margin, rel=1e-7)
    assert gradient_delay_margin(q, g, 1.5, 0.7).margin == pytest.approx(
        gradient_delay_margin(p, g, 1.5, 0.7).margin, rel=1e-10)


@pytest.mark.parametrize(("name", "estimator"), [("triangle", None), ("tetrahedron", "velocity"),
                                                 ("hexagon", "gain")])
def test_delayed_linear_simulation_changes_stability_at_the_margin(name: str, estimator: str | None) -> None:
    p, g = _shape(name)
    lin = delayed_linearisation(p, g, 1.0, 1.0, estimator=estimator)
    tau = general_delay_margin(lin).margin
    A = lin.A0 + lin.A1
    x0 = np.zeros(lin.A0.shape[0])  # the stiffest shape mode, the one the delay destabilises
    x0[: p.size] = _stiffest(p, g)
    for factor, grows in [(0.8, False), (1.2, True)]:
        xs = simulate_delayed(lambda x, xd: lin.A0 @ x + lin.A1 @ xd, x0, factor * tau, duration=600 * tau,
                              steps_per_tau=10)
        # (A0 + A1) x vanishes on the rigid-body modes: what is left decays or grows
        growth = _growth(np.linalg.norm(xs @ A.T, axis=1))
        assert (growth > 0.4) if grows else (growth < -0.4), (factor, growth)


def _nonlinear_growth(law: GradientLaw | MotionLaw, tau: float, duration: float, seed: int) -> float:
    f = law.formation
    n, m = f.shape.shape
    rng = np.random.default_rng(seed)
    p0 = f.shape + 0.01 * _stiffest(f.shape, f.graph).reshape(n, m) + 1e-4 * rng.normal(size=(n, m))
    v0 = law.A_v @ (f.graph.B.T @ f.shape) if isinstance(law, MotionLaw) else np.zeros((n, m))

    def rhs(x: FloatArray, xd: FloatArray) -> FloatArray:
        v = x[n * m:].reshape(n, m)
        pd = xd[: n * m].reshape(n, m)
        # relative positions delayed, own velocity current: the velocity enters only as -c1 v
        u = law.rates(pd, v, np.zeros(0))[0]
        return np.concatenate([v.ravel(), u.ravel()])

    xs = simulate_delayed(rhs, np.concatenate([p0.ravel(), v0.ravel()]), tau, duration, steps_per_tau=10)
    z = np.einsum("kjm,ej->kem", xs[:, : n * m].reshape(-1, n, m), f.graph.B.T)
    e = np.abs(np.einsum("kei,kei->ke", z, z) - f.d2_head).max(axis=1)
    return _growth(e)


@pytest.mark.parametrize("name", ["tetrahedron", "hexagon"])
def test_nonlinear_gradient_law_with_a_delay_buffer(name: str) -> None:
    p, g = _shape(name)
    law = GradientLaw(Formation(g, p, np.zeros(g.num_edges)), c1=1.0, c2=1.0)
    tau = delay_margin(p, g, 1.0, 1.0).margin
    assert _nonlinear_growth(law, 0.8 * tau, 600 * tau, seed=0) < -0.4
    assert _nonlinear_growth(law, 1.2 * tau, 600 * tau, seed=0) > 0.4


@pytest.mark.parametrize("omega", [0.0, 0.4])
def test_motion_law_with_a_delay_buffer(omega: float) -> None:
    """A translating formation: the desired shape moving at v_c solves the delayed law exactly,
    so the margin of its linearisation is exact. Spinning at omega the delayed measurements see
    the formation turned back by omega tau: the prediction still holds within 20% at 0.4 rad/s."""
    p, g = _shape("tetrahedron")
    f = Formation(g, p, np.zeros(g.num_edges))
    law = MotionLaw(f, c1=1.0, c2=1.0, params=design_motion(p, g, np.array([0.6, 0.0, 0.3]), np.array([0, 0, omega])))
    dm = delay_margin(p, g, 1.0, 1.0, motion=law.A)
    assert _nonlinear_growth(law, 0.8 * dm.margin, 600 * dm.margin, seed=1) < -0.4
    assert _nonlinear_growth(law, 1.2 * dm.margin, 600 * dm.margin, seed=1) > 0.4


def test_summary_reports_the_margin_of_the_scenario_law() -> None:
    def analysis(name: str, **over: object) -> tuple[dict[str, object], Formation]:
        scn = testbed.load(name, overrides=over)
        built = build(scn, name)
        return skeleton_of(scn, built.formation, built.law, built.p0, built.v0, built.analysis, name)["analysis"], \
            built.formation

    a, f = analysis("paper/tetra-mismatch", **{"guidance.c1": 3.0, "guidance.c2": 0.02})
    assert a["delay_margin"] == pytest.approx(gradient_delay_margin(f.shape, f.graph, 3.0, 0.02).margin, rel=1e-9)
    assert a["delay"]["method"] == "closed-form" and a["delay"]["exact"] is False  # the paper's mismatches
    a, f = analysis("paper/tetra-estimator")
    lin = delayed_linearisation(f.shape, f.graph, 1.0, 1.0, estimator="velocity")
    assert a["delay_margin"] == pytest.approx(general_delay_margin(lin).margin, rel=1e-9)
    a, _ = analysis("paper/tetra-estimator-printed-sign")
    assert a["delay_margin"] == 0.0  # unstable without any delay
