"""Sensing (testbed.sensing, guidance.views): each agent's view, the per-agent law, the network.

The per-agent form of every built-in law equals its perfect-network form at the true view; each
agent's output depends only on its own rows of the view (a loop reference agent by agent); the
compiled view kernel and network equal their numpy references; latency, rate, dropout, range and
heading do what they say; and the gradient terms are rotation-equivariant while the motion terms
are not.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

import testbed
from guidance.graph import FloatArray
from guidance.laws import GradientLaw, MotionLaw, VelocityEstimatorLaw, supports_view
from guidance.motion import design_motion
from guidance.views import View, perfect_view
from testbed.api import load, plant_of, run
from testbed.assemble.build import build
from testbed.errors import InputError
from testbed.plants.ideal import kernels
from testbed.plugins import LAWS
from testbed.sensing import counter_rng
from testbed.sensing.network import Network, rotation
from tests.test_kernels import _laws

pytestmark = pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="numba not installed")
NET = "scenarios/network"


def _view(law: GradientLaw, rng: np.random.Generator, lost: float = 0.3) -> View:
    """A view where the two ends of every edge disagree and some edges are lost to one end."""
    f = law.formation
    p = f.shape + rng.normal(0, 0.1, f.shape.shape)
    z = p[f.graph.tails] - p[f.graph.heads]
    seen_t = (rng.random(z.shape[0]) >= lost).astype(float)
    seen_h = (rng.random(z.shape[0]) >= lost).astype(float)
    z_t = (z + rng.normal(0, 0.05, z.shape)) * seen_t[:, None]
    z_h = (z + rng.normal(0, 0.05, z.shape)) * seen_h[:, None]
    return View(z_t, z_h, rng.normal(0, 0.3, p.shape), seen_t, seen_h)


@pytest.mark.parametrize(("dim", "n", "seed"), [(2, 6, 0), (3, 5, 1), (3, 40, 2)])
def test_the_view_of_a_perfect_network_is_the_law(dim: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for law in _laws(dim, n, seed):
        assert supports_view(law)
        f = law.formation
        p = f.shape + rng.normal(0, 0.1, f.shape.shape)
        v = rng.normal(0, 0.3, p.shape)
        s = law.initial_state() + rng.normal(0, 0.1, law.state_size)
        a_ref, r_ref = law.rates(p, v, s)
        a, r = law.rates_view(perfect_view(p, v, f.graph), s)  # type: ignore[attr-defined]
        # z = p_t - p_h against Bᵀ p: equal up to the rounding of the product
        np.testing.assert_allclose(a, a_ref, rtol=1e-12, atol=1e-12, err_msg=law.name)
        np.testing.assert_allclose(r, r_ref, rtol=1e-12, atol=1e-12, err_msg=law.name)


@pytest.mark.parametrize(("dim", "n", "seed"), [(2, 6, 3), (3, 5, 4), (3, 60, 5)])
def test_compiled_views_equal_the_numpy_views(dim: int, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for law in _laws(dim, n, seed):
        fast = kernels.ViewRates.of(law)
        assert fast.kernel is not None
        view = _view(law, rng)  # type: ignore[arg-type]
        s = law.initial_state() + rng.normal(0, 0.1, law.state_size)
        a_ref, r_ref = law.rates_view(view, s)  # type: ignore[attr-defined]
        a, r = fast(view, s)
        np.testing.assert_allclose(a, a_ref, rtol=1e-12, atol=1e-12, err_msg=law.name)
        np.testing.assert_allclose(r, r_ref, rtol=1e-12, atol=1e-12, err_msg=law.name)


def test_each_agent_acts_on_its_own_rows_only() -> None:
    """Agent by agent, with loops (the slow reference): the gradient and the velocity estimator
    from what that agent measured, nothing else."""
    rng = np.random.default_rng(7)
    law = next(x for x in _laws(3, 8, 7) if isinstance(x, VelocityEstimatorLaw) and x.sign < 0)
    f, g = law.formation, law.formation.graph
    view = _view(law, rng)
    s = rng.normal(0, 0.1, g.num_edges)
    u, ds = law.rates_view(view, s)
    d2, mu = f.d2_head, f.mismatch
    for i in range(g.n):
        want = -law.c1 * view.v[i]
        for k, (t, h) in enumerate(g.edges):
            if t == i:
                zt = view.z_tail[k]
                e_own = (zt @ zt - (d2[k] - mu[k]) - s[k]) * view.seen_tail[k]
                want = want - law.c2 * zt * e_own
            if h == i:
                zh = view.z_head[k]
                want = want + law.c2 * zh * ((zh @ zh - d2[k]) * view.seen_head[k])
        np.testing.assert_allclose(u[i], want, rtol=1e-12, atol=1e-12)
    for k, (t, _) in enumerate(g.edges):
        assert ds[k] == pytest.approx(-view.z_tail[k] @ view.v[t], rel=1e-12, abs=1e-15)


def test_a_subclass_that_changes_rates_only_has_no_view() -> None:
    law = _laws(2, 5, 0)[0]

    assert supports_view(law)
    assert not supports_view(_Doubled(law.formation))


# --- rotation: the gradient terms are equivariant, the motion terms are not -------------------------


def test_heading_errors_keep_the_gradient_equilibrium_and_move_the_motion_one() -> None:
    """At the desired shape each agent's rotated gradient vanishes (e = 0 in any frame), so the
    gradient law's equilibrium is the same; the motion law's steady velocities A z, rotated per
    agent, are no longer a rigid motion."""
    law = next(x for x in _laws(3, 6, 1) if isinstance(x, GradientLaw))
    f = replace(law.formation, mismatch=np.zeros(law.formation.graph.num_edges))
    g = f.graph
    rng = np.random.default_rng(3)
    heading = rng.uniform(-0.1, 0.1, g.n)
    R = rotation(heading, 3)

    def rotated(p: FloatArray, v: FloatArray) -> View:
        z = p[g.tails] - p[g.heads]
        ones = np.ones(g.num_edges)
        return View(np.einsum("kij,kj->ki", R[g.tails], z), np.einsum("kij,kj->ki", R[g.heads], z), v, ones, ones)

    grad = GradientLaw(f, 2.0, 0.5)
    u, _ = grad.rates_view(rotated(f.shape, np.zeros_like(f.shape)), np.zeros(0))
    np.testing.assert_allclose(u, 0.0, atol=1e-12)
    moving = MotionLaw(f, 2.0, 0.5, params=design_motion(f.shape, g, np.array([0, 0, 0.3]), np.array([0, 0, 0.3])))
    v_true = moving.rates(f.shape, np.zeros_like(f.shape), np.zeros(0))[0] / moving.c1  # steady v = A z / c1
    u_rot, _ = moving.rates_view(rotated(f.shape, v_true), np.zeros(0))
    np.testing.assert_allclose(moving.rates(f.shape, v_true, np.zeros(0))[0], 0.0, atol=1e-12)
    assert np.abs(u_rot).max() > 1e-3  # with the headings the same velocities are no longer steady


# --- the network ---------------------------------------------------------------------------------


def _network(sets: list[str], compiled: bool, scenario: str = "dropout-30",
             relative_velocity: bool = False) -> tuple[Network, np.random.Generator]:
    b = build(load(f"{NET}/{scenario}.yaml", ["expect=[]", *sets]))
    assert b.links is not None
    rng = np.random.default_rng(5)
    v0 = b.v0 if relative_velocity else None
    return Network(b.links, b.formation.graph, b.p0, np.random.default_rng(11), compiled=compiled, v0=v0), rng


@pytest.mark.parametrize("scenario", ["dropout-30", "range-loses-edge"])  # 3D and 2D
def test_compiled_network_equals_the_numpy_network(scenario: str) -> None:
    sets = ["sensing.latency={uniform: [0.0, 0.05]}", "sensing.dropout=0.4", "sensing.position_noise=0.01",
            "sensing.velocity_noise=0.02", "sensing.range=2.3", "sensing.range_bias=[0.01, 0, -0.02, 0]",
            "sensing.heading_error=[0.1, -0.05, 0, 0.2]", "sensing.rate=100", "sensing.clock.rate=250",
            "sensing.clock.jitter=0.004", "sensing.clock.random_phase=true"]
    ref, rng = _network(sets, compiled=False, scenario=scenario)
    fast, _ = _network(sets, compiled=True, scenario=scenario)
    p = ref.hist[0].copy()
    for j in range(400):
        p = p + rng.normal(0, 0.02, p.shape)
        v = rng.normal(0, 0.1, p.shape)
        a, b = ref.tick(j, p, v), fast.tick(j, p, v)
        for x, y in ((a.z_tail, b.z_tail), (a.z_head, b.z_head), (a.v, b.v), (a.seen_tail, b.seen_tail)):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-14)
        np.testing.assert_array_equal(ref.fired, fast.fired)
    a_sum, b_sum = ref.summary(), fast.summary()
    # ages are fractional ticks (the uniform latency): their sums differ in the order of addition
    assert a_sum.pop("mean_age") == pytest.approx(b_sum.pop("mean_age"), rel=1e-12)
    assert a_sum == b_sum
    assert ref.summary()["lost_edges"]  # the range mattered
    assert 0.0 < ref.summary()["delivered_fraction"] < 0.6  # at most the 60% the dropout lets through


# --- relative velocities ---------------------------------------------------------------------------

REL_SETS = ["sensing.latency={uniform: [0.0, 0.05]}", "sensing.dropout=0.4", "sensing.position_noise=0.01",
            "sensing.relative_velocity_noise=0.03", "sensing.agents.2.relative_velocity_noise=0.1",
            "sensing.range=2.3", "sensing.heading_error=[0.1, -0.05, 0, 0.2]", "sensing.rate=100",
            "sensing.clock.rate=250", "sensing.clock.jitter=0.004", "sensing.clock.random_phase=true"]


@pytest.mark.parametrize("scenario", ["dropout-30", "range-loses-edge"])  # 3D and 2D
def test_compiled_relative_velocities_equal_the_numpy_ones_and_move_nothing_else(scenario: str) -> None:
    """Noise, a latency between ticks, dropout, range and heading on both paths: the same relative
    velocities; and the relative positions are the very numbers of a network that measures none."""
    ref, rng = _network(REL_SETS, compiled=False, scenario=scenario, relative_velocity=True)
    fast, _ = _network(REL_SETS, compiled=True, scenario=scenario, relative_velocity=True)
    plain, _ = _network(REL_SETS, compiled=True, scenario=scenario)
    assert plain.vhist is None and plain.view().zdot_tail is None  # no velocity history kept
    p = ref.hist[0].copy()
    for j in range(400):
        p = p + rng.normal(0, 0.02, p.shape)
        v = rng.normal(0, 0.1, p.shape)
        a, b, c = ref.tick(j, p, v), fast.tick(j, p, v), plain.tick(j, p, v)
        assert a.zdot_tail is not None and a.zdot_head is not None and b.zdot_tail is not None
        np.testing.assert_allclose(a.zdot_tail, b.zdot_tail, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.zdot_head, b.zdot_head, rtol=1e-12, atol=1e-14)
        for x, y in ((b.z_tail, c.z_tail), (b.z_head, c.z_head), (b.v, c.v), (b.seen_head, c.seen_head)):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(a.zdot_tail[a.seen_tail == 0], 0.0)  # a lost edge: nothing held
    a_sum, b_sum = ref.summary(), fast.summary()
    assert a_sum.pop("mean_age") == pytest.approx(b_sum.pop("mean_age"), rel=1e-12)
    assert a_sum == b_sum and a_sum["lost_edges"]  # the range mattered


def test_relative_velocities_under_constant_accelerations_are_the_truth_latency_ago() -> None:
    """Agents at constant accelerations: v is linear in time, so the interpolated measurement at
    tick j is exactly ż at j - 5.65 ticks (v0 before the start), rotated by the measurer's heading."""
    sets = ["sensing.dropout=0", "sensing.latency=0.0113", "sensing.heading_error=[0.3, 0, -0.2, 0]"]
    net, _ = _network(sets, compiled=True, relative_velocity=True)
    gen = np.random.default_rng(4)
    p0, v0, acc = net.hist[0].copy(), gen.normal(0, 1, net.hist[0].shape), gen.normal(0, 1, net.hist[0].shape)
    assert net.vhist is not None
    net.vhist[...] = v0  # the state before the start
    R = rotation(net.links.heading[net.links.measurer], 3)
    for j in range(30):
        view = net.tick(j, p0 + v0 * j + 0.5 * acc * j * j, v0 + acc * j)
        src = max(j - 5.65, 0.0)
        vel = v0 + acc * src
        want = np.einsum("kij,kj->ki", R, vel[net.link_tail] - vel[net.link_head])
        assert view.zdot_tail is not None and view.zdot_head is not None
        np.testing.assert_allclose(np.concatenate([view.zdot_tail, view.zdot_head]), want, atol=1e-11)


def test_one_measurement_carries_both_the_position_and_the_velocity() -> None:
    """Under 50 % dropout each link holds an older or newer measurement; under constant relative
    accelerations its ż tells the time of the truth behind it (ż is linear, so exact), and its z is
    the truth interpolated at that very time (the dropout coin and the latency are shared)."""
    net, _ = _network(["sensing.dropout=0.5", "sensing.latency=0.0113"], compiled=True, relative_velocity=True)
    gen = np.random.default_rng(6)
    p0, v0, acc = net.hist[0].copy(), gen.normal(0, 1, net.hist[0].shape), gen.normal(0, 1, net.hist[0].shape)
    assert net.vhist is not None
    net.vhist[...] = v0
    t, h = net.link_tail, net.link_head
    dp, dv, da = p0[t] - p0[h], v0[t] - v0[h], acc[t] - acc[h]
    for j in range(60):
        view = net.tick(j, p0 + v0 * j + 0.5 * acc * j * j, v0 + acc * j)
    assert view.zdot_tail is not None and view.zdot_head is not None
    zdot, z = np.concatenate([view.zdot_tail, view.zdot_head]), np.concatenate([view.z_tail, view.z_head])
    src = np.einsum("ij,ij->i", zdot - dv, da) / np.einsum("ij,ij->i", da, da)  # ż = dv + da src
    k = np.rint(src + 0.65)[:, None]  # the base tick after the truth: z between ticks k - 1 and k
    np.testing.assert_allclose(k - 0.65, src[:, None], atol=1e-9)

    def rel(q: FloatArray) -> FloatArray:
        return dp + dv * q + 0.5 * da * q * q

    np.testing.assert_allclose(z, rel(k) + 0.65 * (rel(k - 1) - rel(k)), rtol=1e-12)
    assert np.ptp(src) >= 1.0 and src.max() == pytest.approx(59 - 5.65)  # links hold measurements of different ages


def test_latency_is_the_state_its_delay_ago_and_the_rate_holds_it() -> None:
    """Agents moving at constant velocities: each link's measurement at tick j is z at tick
    j - delay (the initial state before the start), refreshed every ``period`` ticks."""
    net, _ = _network(["sensing.dropout=0", "sensing.latency=0.01", "sensing.rate=100"], compiled=True)
    L = net.links
    assert set(L.delay.tolist()) == {5} and set(L.period.tolist()) == {5}  # dt 0.002
    p0 = net.hist[0].copy()
    vel = np.random.default_rng(1).normal(0, 1, p0.shape)
    g_t, g_h = net.link_tail, net.link_head
    for j in range(40):
        view = net.tick(j, p0 + vel * j, vel)
        last = j - j % 5  # the latest measurement tick
        src = max(last - 5, 0)
        z = (p0 + vel * src)[g_t] - (p0 + vel * src)[g_h]
        np.testing.assert_allclose(np.concatenate([view.z_tail, view.z_head]), z, atol=1e-12)
    assert net.summary()["max_age"] == pytest.approx(0.018)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_latency_between_ticks_reads_the_truth_in_between(compiled: bool) -> None:
    """0.0113 s on 2 ms ticks is 5.65 ticks: agents at constant velocities are measured where they
    were 0.0113 s ago (linear between ticks is exact for them; the start clamps to the initial
    state), and the ages count the fraction."""
    net, _ = _network(["sensing.dropout=0", "sensing.latency=0.0113"], compiled=compiled)
    L = net.links
    assert set(L.delay.tolist()) == {5} and np.allclose(L.delay_frac, 0.65)
    p0 = net.hist[0].copy()
    vel = np.random.default_rng(2).normal(0, 1, p0.shape)
    g_t, g_h = net.link_tail, net.link_head
    for j in range(30):
        view = net.tick(j, p0 + vel * j, vel)
        src = max(j - 5.65, 0.0)
        z = (p0 + vel * src)[g_t] - (p0 + vel * src)[g_h]
        np.testing.assert_allclose(np.concatenate([view.z_tail, view.z_head]), z, atol=1e-12)
    assert net.summary()["max_age"] == pytest.approx(0.0113)
    assert net.summary()["mean_age"] < 0.0113  # the first ticks read the start, less old


def test_heading_rotates_what_an_agent_measures_and_keeps_the_distance() -> None:
    net, _ = _network(["sensing.dropout=0", "sensing.heading_error=[0.3, 0, 0, 0]"], compiled=True)
    p = net.hist[0]
    view = net.tick(0, p, np.zeros_like(p))
    z = p[net.tails] - p[net.heads]
    by_1 = net.tails == 0
    np.testing.assert_allclose(view.z_tail[~by_1], z[~by_1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(view.z_tail, axis=1), np.linalg.norm(z, axis=1), rtol=1e-12)
    R = rotation(np.array([0.3]), 3)[0]
    np.testing.assert_allclose(view.z_tail[by_1], z[by_1] @ R.T, atol=1e-12)


def test_dropout_delivers_its_fraction() -> None:
    """A binomial count: 1 - q within five standard deviations."""
    net, _ = _network(["sensing.dropout=0.3"], compiled=True)
    p = net.hist[0]
    for j in range(2000):
        net.tick(j, p, np.zeros_like(p))
    count = net.summary()["measurements"]
    assert count == 2000 * 2 * net.E
    sd = np.sqrt(0.3 * 0.7 / count)
    assert abs(net.summary()["delivered_fraction"] - 0.7) < 5 * sd  # type: ignore[operator]


# --- runs ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("clock", [250, 5])  # 5 Hz: measurements wait longer than the buffer's margin
def test_the_compiled_sampled_plant_equals_the_numpy_one(clock: int) -> None:
    """The compiled plant makes a measurement when its agent next uses it (or before its truth
    leaves the buffer); the numpy one at once: the same states."""
    ref = "vehicles/tetra-point-mass-estimator"
    sets = ["plant=ideal", "expect=[]", "sim.duration=2", "sensing.latency={uniform: [0.01, 0.03]}",
            "sensing.dropout=0.2", "sensing.position_noise=0.01", "sensing.heading_error=0.05",
            f"sensing.clock.rate={clock}", "sensing.clock.random_phase=true"]
    fast = plant_of(build(load(ref, sets)))
    slow = plant_of(build(load(ref, sets)))
    slow._law_args = None  # type: ignore[attr-defined]  # the per-step numpy path
    slow.network.compiled = False  # type: ignore[attr-defined]
    for step in range(50, 1001, 50):
        fast.advance_to(step)
        slow.advance_to(step)
        for a, b in zip(fast.state(), slow.state(), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


@dataclass(frozen=True, eq=False)
class _Doubled(GradientLaw):
    """A plugin law written against the old contract: ``rates`` only."""

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        u, ds = super().rates(p, v, s)
        return 2 * u, ds


def test_a_law_without_a_view_runs_on_a_perfect_network_only() -> None:
    testbed.register_law("doubled-gradient", lambda f, params, ctx: _Doubled(f, params.c1, params.c2), order=2)
    try:
        sets = ["guidance.law=doubled-gradient", "expect=[]"]
        build(load(f"{NET}/sensor-5hz.yaml", [*sets, "sensing.rate=null"]))  # a perfect network: fine
        with pytest.raises(InputError, match="no per-agent form"):
            build(load(f"{NET}/sensor-5hz.yaml", sets))
    finally:
        LAWS.remove("doubled-gradient")


def test_vehicles_act_on_their_views(tmp_path: Path) -> None:
    """Quadrotors under a 5 Hz sensor: the summary's network block and the recorded measurements."""
    res = run("vehicles/tetra-point-mass-estimator", overrides=["sim.duration=3", "expect=[]", "sensing.rate=5"])
    net = res.summary["network"]
    assert net["max_age"] == pytest.approx(0.19, abs=1e-9)  # the guidance period 0.01 s: ages 0 ... 0.19 s
    seen = res.samples.extras["sensed_seen"]  # type: ignore[union-attr]
    assert seen.shape[1] == 3 and seen[-1].all()


@pytest.mark.skipif(not kernels.HAVE_NUMBA, reason="needs numba")
def test_counter_based_draws_are_the_same_on_both_paths_and_standard() -> None:
    key, width, m = 0xF234567890123457, 3000, 3
    items = np.arange(width)
    ref = counter_rng.normals(key, 7, width, items, m)
    out, fast = np.zeros(3), np.zeros((width, m))
    for i in range(width):
        counter_rng.normals_into(np.uint64(key), 7, width, i, m, out)
        fast[i] = out
    hz_tail = np.abs(ref) > counter_rng.ZIG_R  # beyond the base layer: the rejection loop ran
    assert hz_tail.any()
    np.testing.assert_allclose(fast, ref, rtol=1e-15, atol=0.0)
    u = counter_rng.uniform_at(key, 7, width, items)
    assert np.array_equal(u, [counter_rng.uniform_one(np.uint64(key), 7, width, i) for i in range(width)])
    # the distributions: N(0, 1) and U[0, 1) within 5 standard errors of 10^5 draws each
    x = counter_rng.normals(key, 0, 100_000, np.arange(100_000), 1).ravel()
    se = 1.0 / np.sqrt(x.shape[0])
    assert abs(x.mean()) < 5 * se and abs(x.var() - 1.0) < 5 * np.sqrt(2.0) * se
    p3 = 2 * 0.0013498980316301  # P(|x| > 3)
    assert abs(np.mean(np.abs(x) > 3.0) - p3) < 5 * np.sqrt(p3 * (1 - p3)) * se
    v = counter_rng.uniform_at(key, 0, 100_000, np.arange(100_000))
    assert abs(v.mean() - 0.5) < 5 * se / np.sqrt(12) and 0.0 <= v.min() and v.max() < 1.0


def test_an_integrator_the_network_replaces_is_a_warning() -> None:
    """On an imperfect network the ideal plant is exact-hold: an explicit sim.integrator is not used."""
    quiet = build(load(f"{NET}/dropout-30.yaml", ["expect=[]"]))
    loud = build(load(f"{NET}/dropout-30.yaml", ["expect=[]", "sim.integrator=rk4"]))
    assert not any("exact-hold" in w for w in quiet.analysis["warnings"])
    assert any("sim.integrator rk4 is not used" in w for w in loud.analysis["warnings"])
    unused = build(load(f"{NET}/dropout-30.yaml", ["expect=[]", "sensing.agents.2.relative_velocity_noise=0.1"]))
    assert not any("relative_velocity_noise" in w for w in quiet.analysis["warnings"])
    assert any("relative_velocity_noise is not used" in w for w in unused.analysis["warnings"])
