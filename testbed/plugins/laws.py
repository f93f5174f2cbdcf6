"""Guidance laws by name: their YAML parameters (a ``guidance`` branch each) and how to build them.

A law entry is a factory ``factory(formation, params, context) -> Law`` (see
:class:`guidance.laws.Law`) with the pydantic model of its ``guidance`` block, a subclass of
:class:`LawParams` that adds the law's own fields to the common ones (``law``, ``c1``, ``c2``,
``rate``). The factory raises :class:`testbed.errors.InputError` with ``field`` set (for
example ``guidance.mu_hat0``) for what needs the framework to check (counts per edge).

``analyse(formation, law, params, p0, v0)`` may add law-specific keys to the summary's
``analysis`` block (listed in ``provides``); the built-in ones add the bound of Theorem est and
Assumption 1 of Theorem est2.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np
from pydantic import Field, model_validator

from guidance.analysis import check_assumption1, estimator_error_bound
from guidance.graph import FloatArray, relative_positions, squared_errors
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
from guidance.motion import MotionParameters, design_motion
from testbed.errors import InputError
from testbed.fields import Finite, PositiveFloat, StrictModel, Vector
from testbed.plugins.registry import GROUPS, Registry


class LawParams(StrictModel):
    """The ``guidance`` block: fields common to every law (a law's params model subclasses it)."""

    law: str = Field(description="the guidance law (testbed list-laws... see README: Guidance laws)")
    c1: PositiveFloat = Field(1.0, description="damping gain [1/s]")
    c2: PositiveFloat = Field(1.0, description="shape gain [1/(m^2 s^2)]")
    rate: PositiveFloat | None = Field(
        None, description="guidance rate on vehicles, a whole number of tracking periods [Hz] (default: every "
        "tracking tick)")


@dataclass(frozen=True)
class LawContext:
    """What a law factory gets besides the formation and its parameters.

    range_bias: (n,) m, per-agent range-sensor bias (every distance agent i measures reads
    longer by b_i), or None.
    """

    range_bias: FloatArray | None = None


class LawFactory(Protocol):
    def __call__(self, formation: Formation, params: Any, context: LawContext) -> Law: ...


Analyse = Callable[[Formation, Law, Any, FloatArray, FloatArray], dict[str, Any]]


@dataclass(frozen=True)
class LawEntry:
    """A registered law. ``order``: 2 outputs desired accelerations, 1 desired velocities."""

    name: str
    factory: LawFactory
    params: type[LawParams]
    order: int
    has_estimator: bool
    has_motion: bool
    description: str = ""
    analyse: Analyse | None = None
    provides: frozenset[str] = frozenset()


def _register(name: str, factory: Any) -> None:
    register_law(name, factory)


LAWS: Registry[LawEntry] = Registry("law", GROUPS["laws"], _register)


def register_law(
    name: str,
    factory: Any,
    *,
    params: type[LawParams] | None = None,
    order: int | None = None,
    has_estimator: bool | None = None,
    has_motion: bool | None = None,
    description: str | None = None,
    analyse: Analyse | None = None,
    provides: frozenset[str] | None = None,
    replace: bool = False,
) -> None:
    """Register a law: ``factory(formation, params, context) -> Law`` (see :class:`LawFactory`).

    Every keyword left out is read from an attribute of the factory with the same name (so a
    class with ``params``, ``order``, ``has_estimator``, ``has_motion`` and ``description``
    attributes registers as it is: what an entry point names).
    """

    def attr(value: Any, key: str, default: Any) -> Any:
        return value if value is not None else getattr(factory, key, default)

    p = attr(params, "params", LawParams)
    if not (isinstance(p, type) and issubclass(p, LawParams)):
        raise TypeError(f"law {name!r}: params must be a subclass of testbed.LawParams, got {p!r}")
    o = attr(order, "order", 2)
    if o not in (1, 2):
        raise ValueError(f"law {name!r}: order is 1 (desired velocities) or 2 (desired accelerations), got {o!r}")
    doc = attr(description, "description", None) or (getattr(factory, "__doc__", None) or "").strip().split("\n")[0]
    LAWS.add(name, LawEntry(name, factory, p, int(o), bool(attr(has_estimator, "has_estimator", False)),
                            bool(attr(has_motion, "has_motion", False)), doc, attr(analyse, "analyse", None),
                            frozenset(attr(provides, "provides", frozenset()))), replace=replace)


def law_entry(name: str) -> LawEntry:
    return LAWS.get(name)


# --- the built-in laws ----------------------------------------------------------------------------


class EstimatorParams(LawParams):
    mu_hat0: Vector | None = Field(None, description="the estimators' initial state, one per edge [m^2] "
                                                     "(default 0)")


class VelocityEstimatorParams(EstimatorParams):
    estimator_sign: Literal[-1, 1] = Field(
        -1, description="d(mu_hat)/dt = sign · D_zᵀ S̄1ᵀ v: -1 is the theorem's estimator, +1 the sign printed in "
        "its proof (which diverges)")


class GainEstimatorParams(EstimatorParams):
    kappa: PositiveFloat = Field(1.0, description="estimator gain [1/s]")


class MotionDesign(StrictModel):
    """Motion parameters: explicit (mu, mu_tilde) per edge, or designed from body-frame velocities."""

    mu: Vector | None = Field(None, description="tails' motion parameters, one per edge [1/s]")
    mu_tilde: Vector | None = Field(None, description="heads' motion parameters, one per edge [1/s]")
    velocity: Vector | None = Field(None, description="desired centroid velocity in the shape's body frame [m/s]")
    angular_velocity: Finite | Vector | None = Field(
        None, description="desired angular velocity in the body frame (a scalar about +z in 2D) [rad/s]")

    @model_validator(mode="after")
    def _explicit_or_designed(self) -> MotionDesign:
        explicit = self.mu is not None or self.mu_tilde is not None
        designed = self.velocity is not None or self.angular_velocity is not None
        if explicit and designed:
            raise ValueError("give either mu and mu_tilde, or velocity and angular_velocity, not both")
        if explicit and (self.mu is None or self.mu_tilde is None):
            raise ValueError("explicit motion parameters need both mu and mu_tilde")
        if not explicit and not designed:
            raise ValueError("give mu and mu_tilde, or velocity and/or angular_velocity")
        return self

    @property
    def designed(self) -> bool:
        return self.mu is None


class MotionSpec(MotionDesign):
    acceleration_term: Literal["distributed", "full"] = Field(
        "distributed", description="A_a replaced by an equivalent on each agent's own edges, or A_v Bᵀ A_v as "
        "printed")


MOTION_FIELD = "mu and mu_tilde per edge, or the body-frame velocity and angular velocity to design them from"


class MotionParams(LawParams):
    motion: MotionSpec = Field(description=MOTION_FIELD)


class FirstOrderMotionParams(LawParams):
    motion: MotionDesign = Field(description=MOTION_FIELD)


def _per_edge(values: list[float] | None, formation: Formation, field: str) -> FloatArray | None:
    if values is None:
        return None
    E = formation.graph.num_edges
    if len(values) != E:
        raise InputError(f"needs one value per edge ({E}), got {len(values)}", field=field)
    return np.asarray(values, dtype=np.float64)


def motion_parameters(spec: MotionDesign, formation: Formation) -> MotionParameters:
    """Explicit parameters, or the least-norm design for (velocity, angular_velocity)."""
    if not spec.designed:
        mu = _per_edge(spec.mu, formation, "guidance.motion.mu")
        mu_tilde = _per_edge(spec.mu_tilde, formation, "guidance.motion.mu_tilde")
        assert mu is not None and mu_tilde is not None
        return MotionParameters(mu, mu_tilde)
    m = formation.dimension
    vel = np.zeros(m) if spec.velocity is None else np.asarray(spec.velocity, float)
    w = spec.angular_velocity
    omega: Any
    if m == 2:
        omega = 0.0 if w is None else float(w)  # type: ignore[arg-type]  # a scalar in 2D (checked at load)
    else:
        omega = np.zeros(3) if w is None else np.asarray(w, float)
    try:
        return design_motion(formation.shape, formation.graph, vel, omega)
    except ValueError as exc:
        raise InputError(str(exc), field="guidance.motion") from None


def _gradient(formation: Formation, params: LawParams, context: LawContext) -> Law:
    return GradientLaw(formation, c1=params.c1, c2=params.c2, range_bias=context.range_bias)


def _first_order_gradient(formation: Formation, params: LawParams, context: LawContext) -> Law:
    return FirstOrderGradientLaw(formation, c1=params.c1, c2=params.c2, range_bias=context.range_bias)


def _estimator_velocity(formation: Formation, params: VelocityEstimatorParams, context: LawContext) -> Law:
    return VelocityEstimatorLaw(formation, c1=params.c1, c2=params.c2, range_bias=context.range_bias,
                                mu_hat0=_per_edge(params.mu_hat0, formation, "guidance.mu_hat0"),
                                sign=float(params.estimator_sign))


def _estimator_gain(formation: Formation, params: GainEstimatorParams, context: LawContext) -> Law:
    return GainEstimatorLaw(formation, c1=params.c1, c2=params.c2, range_bias=context.range_bias,
                            mu_hat0=_per_edge(params.mu_hat0, formation, "guidance.mu_hat0"), kappa=params.kappa)


def _with_bias_field(build: Callable[[], Law]) -> Law:
    try:
        return build()
    except ValueError as exc:  # a range bias needs a distributed motion matrix
        raise InputError(str(exc), field="sensors.range_bias") from None


def _motion(formation: Formation, params: MotionParams, context: LawContext) -> Law:
    mp = motion_parameters(params.motion, formation)
    return _with_bias_field(lambda: MotionLaw(formation, c1=params.c1, c2=params.c2, range_bias=context.range_bias,
                                              params=mp, acceleration_term=params.motion.acceleration_term))


def _first_order_motion(formation: Formation, params: FirstOrderMotionParams, context: LawContext) -> Law:
    mp = motion_parameters(params.motion, formation)
    return _with_bias_field(lambda: FirstOrderMotionLaw(formation, c1=params.c1, c2=params.c2,
                                                        range_bias=context.range_bias, params=mp))


def _estimator_bound(formation: Formation, law: Law, params: Any, p0: FloatArray, v0: FloatArray) -> dict[str, Any]:
    e0 = squared_errors(relative_positions(p0, formation.graph), formation.d2_head)
    return {"estimator_bound": estimator_error_bound(formation.mismatch, law.initial_state(), v0, e0, params.c2)}


def _assumption1(formation: Formation, law: Law, params: Any, p0: FloatArray, v0: FloatArray) -> dict[str, Any]:
    a1 = check_assumption1(formation.shape, formation.graph, params.c1, params.c2)
    return {"assumption1": {"hurwitz": a1.hurwitz, "max_real_eigenvalue": a1.max_real_eigenvalue}}


def _motion_exactness(formation: Formation, law: Law, params: Any, p0: FloatArray, v0: FloatArray) -> dict[str, Any]:
    return {"acceleration_term_exact": bool(getattr(law, "exact_distributed", True))}


register_law("gradient", _gradient, order=2, description="u = -c1 v - c2 B̄ D_z e (with mismatches: eq. umu)")
register_law("estimator-velocity", _estimator_velocity, params=VelocityEstimatorParams, order=2,
             has_estimator=True, analyse=_estimator_bound, provides=frozenset({"estimator_bound"}),
             description="Theorem est: the velocity-driven estimator, d(mu_hat)/dt = -D_zᵀ S̄1ᵀ v")
register_law("estimator-gain", _estimator_gain, params=GainEstimatorParams, order=2, has_estimator=True,
             analyse=_assumption1, provides=frozenset({"assumption1"}),
             description="Theorem est2: d(mu_hat_k)/dt = kappa (e_k + mu_k - mu_hat_k), needs Assumption 1")
register_law("motion", _motion, params=MotionParams, order=2, has_motion=True, analyse=_motion_exactness,
             provides=frozenset({"acceleration_term_exact"}),
             description="Theorem rec: u = -c1 v - c2 B̄ D_z e + Ā z, A = c1 A_v + A_a")
register_law("first-order-gradient", _first_order_gradient, order=1,
             description="single integrators: desired velocity -c2 B̄ D_z e")
register_law("first-order-motion", _first_order_motion, params=FirstOrderMotionParams, order=1, has_motion=True,
             description="single integrators: desired velocity -c2 B̄ D_z e + Ā_v z")
