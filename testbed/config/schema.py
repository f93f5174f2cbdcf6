"""The scenario schema: every block of a scenario file except the law and vehicle branches.

The schema is a contract: fields may be added, not renamed. Unknown keys are rejected with the
nearest valid name. ``guidance`` and ``plant`` are unions with one branch per registered law and
per registered vehicle and tracker; :func:`testbed.config.model.scenario_model` assembles them
from the registries into the model that validates files.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from testbed.config.own_state import OwnStateSpec
from testbed.config.paths import parse_path
from testbed.config.sensing import SensingSpec
from testbed.fields import (
    Finite,
    NonNegFloat,
    PositiveFloat,
    StrictModel,
    Vector,
    at_most_agents,
    non_negative_seed,
)
from testbed.plugins.laws import LawParams

Vector3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]

# --- formation -------------------------------------------------------------------------------


class PolygonSpec(StrictModel):
    sides: Annotated[int, Field(ge=3, description="number of agents")]
    side: PositiveFloat = Field(description="side length [m]")

    @field_validator("sides")
    @classmethod
    def _not_huge(cls, v: int) -> int:
        return at_most_agents(v)


class SideSpec(StrictModel):
    side: PositiveFloat = Field(description="side length [m]")


class SquareSpec(StrictModel):
    side: PositiveFloat = Field(description="side length [m]")
    diagonal: bool = Field(True, description="add the diagonal 1-3 (without it the square is flexible)")


class RandomFrameworkSpec(StrictModel):
    """A random minimally rigid framework: Henneberg (2D) or tetrahedral insertion (3D)."""

    agents: Annotated[int, Field(ge=2, description="number of agents")]
    side: PositiveFloat = Field(1.0, description="typical edge length [m]")
    seed: int = Field(0, description="seeds the construction (not the run)")

    @field_validator("agents")
    @classmethod
    def _not_huge(cls, v: int) -> int:
        return at_most_agents(v)

    @field_validator("seed")
    @classmethod
    def _seed(cls, v: int) -> int:
        return non_negative_seed(v)


class ShapeSpec(StrictModel):
    """Exactly one of the keys."""

    polygon: PolygonSpec | None = Field(None, description="a regular polygon (2D) with its default graph")
    triangle: SideSpec | None = Field(None, description="an equilateral triangle (2D)")
    square: SquareSpec | None = Field(None, description="a square (2D)")
    tetrahedron: SideSpec | None = Field(None, description="a regular tetrahedron (3D), base 1-2-3 in the xy-plane")
    paper_hexagon: SideSpec | None = Field(None, description="the paper's hexagon (2D) and its nine edges")
    points: list[Vector] | None = Field(None, description="the desired positions, one row per agent [m]")
    random: RandomFrameworkSpec | None = Field(None, description="a random minimally rigid framework")

    @model_validator(mode="after")
    def _one_kind(self) -> ShapeSpec:
        given = [k for k in type(self).model_fields if getattr(self, k) is not None]
        if len(given) != 1:
            kinds = ", ".join(type(self).model_fields)
            raise ValueError(f"give exactly one shape ({kinds}); got {len(given)}: {', '.join(given) or 'none'}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in type(self).model_fields if getattr(self, k) is not None)


class FormationSpec(StrictModel):
    shape: ShapeSpec = Field(description="the desired shape (its body frame: the points' frame at their centroid)")
    incidence: list[list[int]] | None = Field(
        None, description="rows agents, columns edges: +1 tail, -1 head (as printed in the paper)"
    )
    edges: list[Annotated[list[int], Field(min_length=2, max_length=2)]] | None = Field(
        None, description="[tail, head] pairs, agents numbered from 1"
    )
    mismatch: Vector | None = Field(None, description="mu per edge: the tail prescribes d² - mu [m^2]")
    allow_flexible: bool = Field(False, description="run a framework that is not infinitesimally rigid")

    @model_validator(mode="after")
    def _one_graph(self) -> FormationSpec:
        if self.incidence is not None and self.edges is not None:
            raise ValueError("give either incidence or edges, not both")
        return self


# --- initial conditions ----------------------------------------------------------------------


class UniformSpec(StrictModel):
    low: Finite = Field(description="[m]")
    high: Finite = Field(description="[m]")

    @model_validator(mode="after")
    def _order(self) -> UniformSpec:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be greater than low ({self.low})")
        if not math.isfinite(self.high - self.low):
            raise ValueError(f"the range high - low overflows ({self.low} to {self.high})")
        return self


class UniformPositions(StrictModel):
    uniform: UniformSpec = Field(description="each coordinate uniform in [low, high]")


class AroundShapeSpec(StrictModel):
    sigma: NonNegFloat = Field(description="standard deviation per coordinate [m]")
    offset: Vector | None = Field(None, description="where the shape's centroid is placed [m]")


class AroundShapePositions(StrictModel):
    around_shape: AroundShapeSpec = Field(description="the desired shape plus Gaussian noise")


class RandomVelocitySpec(StrictModel):
    max_speed: NonNegFloat = Field(description="random directions, speeds uniform in [0, max_speed] [m/s]")


class RandomVelocities(StrictModel):
    random: RandomVelocitySpec = Field(description="random directions and speeds")


class NormalVelocitySpec(StrictModel):
    sigma: NonNegFloat = Field(description="standard deviation per coordinate [m/s]")


class NormalVelocities(StrictModel):
    normal: NormalVelocitySpec = Field(description="Gaussian velocities, independent per coordinate")


class InitialSpec(StrictModel):
    positions: list[Vector] | UniformPositions | AroundShapePositions = Field(
        description="one row per agent [m], or a random draw")
    velocities: Literal["zero"] | list[Vector] | RandomVelocities | NormalVelocities = Field(
        "zero", description="zero, one row per agent [m/s], or a random draw")
    seed: int = Field(0, description="seeds every random draw of the run")

    @field_validator("seed")
    @classmethod
    def _seed(cls, v: int) -> int:
        return non_negative_seed(v)


# --- simulation ------------------------------------------------------------------------------


class SimSpec(StrictModel):
    duration: PositiveFloat = Field(description="simulated time [s]")
    dt: PositiveFloat = Field(1e-3, description="integrator (or physics) step [s]")
    integrator: Literal["rk4", "semi-implicit", "adaptive"] = Field(
        "rk4", description="ideal plant: fixed-step RK4, semi-implicit Euler, or adaptive DOP853 (rtol, atol)")
    rtol: PositiveFloat = Field(1e-9, description="adaptive integrator: relative tolerance [1]")
    atol: PositiveFloat = Field(1e-9, description="adaptive integrator: absolute tolerance [m, m/s]")
    max_speed: PositiveFloat = Field(1e6, description="a run whose speed exceeds this stops as diverged [m/s]")
    backend: Literal["auto", "numpy", "compiled"] = Field(
        "auto", description="ideal plant: compiled (numba) kernels when available, or the numpy laws"
    )

    @model_validator(mode="after")
    def _steps(self) -> SimSpec:
        if self.dt > self.duration:
            raise ValueError(f"dt ({self.dt}) must not exceed duration ({self.duration})")
        if self.duration / self.dt > 2.0**53:  # step indices and times stay exact below 2^53
            raise ValueError(f"duration / dt = {self.duration / self.dt:.3g} steps, more than 2^53 (about 9e15); "
                             "use a larger dt (or a shorter duration)")
        return self


# --- vehicles --------------------------------------------------------------------------------


class VehicleSpec(StrictModel):
    """A group of agents on one kind of vehicle with one tracking controller (the fields every
    vehicle has; each registered vehicle and tracker adds its typed ``params`` and ``gains``)."""

    vehicle: str = Field(description="a registered vehicle")
    tracker: str | None = Field(None, description="a tracker that drives this vehicle (default: the vehicle's first)")
    agents: list[Annotated[int, Field(ge=1)]] | None = Field(
        None, description="agents (from 1) on this vehicle when the plant is a list; default all"
    )
    altitude: PositiveFloat | None = Field(None, description="flying vehicles in a planar formation: held altitude "
                                                             "[m] (default 2)")
    heading: Literal["hold", "velocity"] = Field("hold", description="yaw held at its start, or facing the velocity")
    own_state: OwnStateSpec | None = Field(None, description="the trackers' own state: the truth (default) or an "
                                                             "estimate from an IMU and position fixes")

    @property
    def params_model(self) -> Any:
        """The vehicle's parameters (a generated model: see the registered vehicle's dataclass)."""
        return getattr(self, "params", None)

    @property
    def gains_model(self) -> Any:
        """The tracker's gains (a generated model), or None for a tracker without gains."""
        return getattr(self, "gains", None)


class TrackingSpec(StrictModel):
    rate: PositiveFloat | None = Field(None, description="tracking rate, a whole number of physics steps [Hz] "
                                                         "(default: every physics step)")
    velocity_gain: PositiveFloat = Field(
        2.0, description="first-order guidance: the velocity loop's a = k (v_des - v) [+ a_ff] [1/s]; "
                         "rule: k = c1 of the second-order law it is compared with"
    )
    velocity_feedforward: bool = Field(
        True, description="first-order guidance: add a_ff = (v_des[k] - v_des[k-1]) / guidance period to the "
                          "velocity loop's acceleration")
    altitude_stiffness: PositiveFloat = Field(4.0, description="altitude hold of flying agents in 2D [1/s^2]")
    altitude_damping: PositiveFloat = Field(4.0, description="altitude hold of flying agents in 2D [1/s]")
    backend: Literal["auto", "numpy"] = Field(
        "auto", description="auto: compiled tracking ticks where available (same commands), numpy: the reference"
    )


class SensorSpec(StrictModel):
    position_noise: NonNegFloat = Field(0.0, description="std of each measured position coordinate [m]")
    velocity_noise: NonNegFloat = Field(0.0, description="std of each measured velocity coordinate [m/s]")
    range_bias: Finite | list[Finite] | None = Field(
        None, description="per agent (or one for all): every distance it measures reads longer by this [m]"
    )


class GustSpec(StrictModel):
    start: NonNegFloat = Field(description="when the gust starts, simulated time [s]")
    duration: PositiveFloat = Field(description="how long the gust lasts [s]")
    velocity: Vector3 = Field(description="wind velocity during the gust, added to the steady wind, world [m/s]")


class WindSpec(StrictModel):
    velocity: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="steady wind, world frame [m/s]")
    gusts: list[GustSpec] = Field(default_factory=list, description="gusts added to the steady wind, in any order")


class WorldSpec(StrictModel):
    collide: bool = Field(False, description="agents collide with each other")
    integrator: Literal["implicitfast", "euler", "rk4", "implicit"] = Field(
        "implicitfast", description="MuJoCo's integrator")
    density: NonNegFloat | None = Field(None, description="fluid density (default: the medium's) [kg/m^3]")
    viscosity: NonNegFloat | None = Field(None, description="fluid viscosity (default: the medium's) [Pa s]")
    current: Annotated[list[Finite], Field(min_length=2, max_length=2)] = Field(
        default_factory=lambda: [0.0, 0.0], description="steady water current acting on vessels, world (x, y) [m/s]")


class RecordSpec(StrictModel):
    every: Annotated[int, Field(ge=1)] | None = Field(
        None, description="record every N steps (default: about 2000 samples per run); no metric depends on it"
    )
    trails: bool = Field(True, description="draw the agents' paths")


class Expectation(StrictModel):
    metric: str = Field(description="dotted path into summary.json, with optional [i]")
    below: Finite | None = Field(None, description="holds when the metric is less than this [the metric's unit]")
    above: Finite | None = Field(None, description="holds when the metric is greater than this [the metric's unit]")
    near: Finite | None = Field(None, description="holds when |metric - near| <= tol [the metric's unit]")
    tol: NonNegFloat | None = Field(None, description="the tolerance of near [the metric's unit]")
    equals: bool | str | None = Field(None, description="holds when the metric equals this (a status, a flag)")

    @model_validator(mode="after")
    def _condition(self) -> Expectation:
        if self.below is None and self.above is None and self.near is None and self.equals is None:
            raise ValueError("give a condition: below, above, near (with tol) or equals")
        if (self.near is None) != (self.tol is None):
            raise ValueError("near and tol go together")
        return self

    @field_validator("metric")
    @classmethod
    def _metric_syntax(cls, v: str) -> str:
        parse_path(v)
        return v

    @property
    def condition(self) -> str:
        """The kind of condition: equals, near, below or above (the first given)."""
        return next(c for c in ("equals", "near", "below", "above") if getattr(self, c) is not None)


class Scenario(StrictModel):
    """A scenario file (see README: "Scenario files").

    This class types a validated scenario; files are validated by the model that
    :func:`testbed.config.model.scenario_model` generates from it, whose ``guidance`` and
    ``plant`` are the registered laws' and vehicles' branches.
    """

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$",
                               description="also the default output directory runs/<name>")]
    description: str = Field("", description="what the scenario shows")
    dimension: Literal[2, 3] = Field(description="2 (planar) or 3")
    slow: bool = Field(False, description="skipped by the default test run (make test-all runs it)")
    formation: FormationSpec = Field(description="the desired shape, the sensing graph and the mismatches")
    guidance: LawParams
    initial: InitialSpec = Field(description="initial positions and velocities, and the seed of every random draw")
    plant: Literal["ideal"] | VehicleSpec | list[VehicleSpec] = Field(
        "ideal", description="ideal double integrators, one vehicle group, or a list of groups (a mixed fleet)"
    )
    tracking: TrackingSpec = Field(default_factory=lambda: TrackingSpec(),
                                   description="vehicles: the tracking controllers' rate and options")
    sensors: SensorSpec = Field(default_factory=lambda: SensorSpec(), description="the earlier spelling of "
                                "sensing's noise and range bias (vehicle plants; noise on absolute positions)")
    sensing: SensingSpec = Field(default_factory=lambda: SensingSpec(),
                                 description="per-link sensing and the agents' clocks (default: a perfect network)")
    wind: WindSpec = Field(default_factory=WindSpec, description="vehicles: steady wind and gusts")
    world: WorldSpec = Field(default_factory=lambda: WorldSpec(), description="vehicles: the MuJoCo world's options")
    sim: SimSpec = Field(description="duration, step and integrator")
    record: RecordSpec = Field(default_factory=lambda: RecordSpec(), description="what recording.rrd holds")
    expect: list[Expectation] = Field(default_factory=list, description="what the run must show (checked after it)")

    @property
    def groups(self) -> list[VehicleSpec]:
        """The vehicle groups (empty for the ideal plant)."""
        if isinstance(self.plant, str):
            return []
        return list(self.plant) if isinstance(self.plant, list) else [self.plant]
