"""The three integrators of the ideal plant agree, and RK4 converges at fourth order."""

from __future__ import annotations

import numpy as np
import pytest

from guidance import shapes
from guidance.laws import Formation, GainEstimatorLaw, GradientLaw, MotionLaw, VelocityEstimatorLaw
from guidance.motion import MotionParameters
from testbed.plants.ideal.plant import IdealPlant


def _tetra_est() -> tuple[VelocityEstimatorLaw, np.ndarray, np.ndarray]:
    # The paper's example scaled by 1/10 (mismatches by 1/100) and started near the shape: at side
    # 70 the gradient term oscillates at ~100 rad/s and the transient is chaotic, which would test
    # the problem's conditioning rather than the integrators.
    sh = shapes.tetrahedron(7)
    f = Formation(sh.graph, sh.points, 0.01 * np.array([12.14, -41.12, -16.64, -5.91, 0.45, 18.41]))
    rng = np.random.default_rng(1)
    return VelocityEstimatorLaw(f), sh.points + rng.normal(0, 0.3, (4, 3)), rng.uniform(-0.3, 0.3, (4, 3))


def _final(law, p0, v0, integrator: str, dt: float, T: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    plant = IdealPlant(law, p0, v0, dt, integrator, T)  # type: ignore[arg-type]
    plant.advance_to(round(T / dt))
    p, v, s = plant.state()
    return np.concatenate([p.ravel(), v.ravel(), s])


def test_three_integrators_agree_on_theorem_est() -> None:
    law, p0, v0 = _tetra_est()
    ref = _final(law, p0, v0, "adaptive", 1e-3, 2.0)
    rk4 = _final(law, p0, v0, "rk4", 1e-4, 2.0)
    semi = _final(law, p0, v0, "semi-implicit", 1e-5, 2.0)
    scale = np.abs(ref).max()
    assert np.abs(rk4 - ref).max() < 1e-7 * scale
    assert np.abs(semi - ref).max() < 1e-3 * scale  # first order


def test_rk4_is_fourth_order() -> None:
    sh = shapes.tetrahedron(25)
    f = Formation(sh.graph, sh.points, np.zeros(6))
    law = MotionLaw(f, params=MotionParameters(np.array([0.4, -0.1, -0.1, -0.45, -0.45, -0.45]),
                                               np.array([0.1, -0.4, -0.4, -0.15, -0.15, -0.15])))
    rng = np.random.default_rng(0)
    p0, v0 = sh.points + rng.normal(0, 1, (4, 3)), np.zeros((4, 3))
    ref = _final(law, p0, v0, "adaptive", 1e-2, 1.0)
    errs = [np.abs(_final(law, p0, v0, "rk4", dt, 1.0) - ref).max() for dt in (2e-3, 1e-3)]
    assert errs[0] / errs[1] == pytest.approx(16, rel=0.25)


def test_semi_implicit_is_first_order_and_carries_the_estimator_state() -> None:
    sh = shapes.paper_hexagon(5)  # the paper's, scaled by 1/10 for the same reason as above
    mu = 0.001 * np.array([-0.43, 7.09, 0.08, -1.19, -5.55, -0.574, 7.33, 1.85, -1.05])
    f = Formation(sh.graph.reversed(), sh.points, mu)
    law = GainEstimatorLaw(f, kappa=1.0)
    rng = np.random.default_rng(3)
    p0, v0 = sh.points + rng.normal(0, 0.2, (6, 2)), rng.normal(0, 0.05, (6, 2))
    ref = _final(law, p0, v0, "adaptive", 1e-2, 1.0)
    errs = [np.abs(_final(law, p0, v0, "semi-implicit", dt, 1.0) - ref).max() for dt in (2e-3, 1e-3)]
    assert errs[0] / errs[1] == pytest.approx(2, rel=0.2)
    assert np.abs(ref[-9:]).max() > 0  # the estimates moved


def test_state_after_is_one_step_of_the_integrator_on_copies() -> None:
    """IdealPlant.state_after(h): the state h past the current one without moving the plant (the
    vehicle twin's last sample off its step grid), equal to a plant stepped at h."""
    sh = shapes.tetrahedron(2)
    f = Formation(sh.graph, sh.points, np.zeros(6))
    rng = np.random.default_rng(3)
    p0 = sh.points + 0.1 * rng.standard_normal(sh.points.shape)
    v0 = 0.1 * rng.standard_normal(sh.points.shape)
    for backend in ("auto", "numpy"):
        a = IdealPlant(GradientLaw(f, c2=1.0), p0, v0, 0.002, "rk4", 1.0, backend=backend)
        a.advance_to(10)
        before = a.p.copy()
        p, _, _ = a.state_after(0.001)
        np.testing.assert_array_equal(a.p, before)  # the plant did not move
        b = IdealPlant(GradientLaw(f, c2=1.0), p0, v0, 0.001, "rk4", 1.0, backend=backend)
        b.advance_to(21)
        assert np.abs(p - b.p).max() < 1e-9  # RK4 at 2 ms then 1 ms against 1 ms throughout
        assert np.abs(p - before).max() > 1e-6  # it did advance
