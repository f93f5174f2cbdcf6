"""Tracking controllers by name: which vehicles each drives, its gains, and how to make it.

A tracker entry is a factory ``factory(params, gains, options) -> Tracker`` (see
:class:`tracking.Tracker`): ``params`` the vehicle's parameter dataclass, ``gains`` an instance of
the tracker's gains dataclass (None when it has none) with the scenario's values, ``options`` the
group's :class:`TrackerOptions`. The gains dataclass's fields become the typed ``gains`` block of
the scenario.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import tracking as tr
from testbed.plugins.registry import GROUPS, Registry


@dataclass(frozen=True)
class TrackerOptions:
    """Per-group choices a tracker may use. heading: "hold" the start heading, or face the "velocity".
    period: s between tracking ticks, hold: s between guidance ticks (None: unknown)."""

    heading: Literal["hold", "velocity"] = "hold"
    period: float | None = None
    hold: float | None = None


class TrackerFactory(Protocol):
    def __call__(self, params: Any, gains: Any, options: TrackerOptions) -> Any: ...


@dataclass(frozen=True)
class TrackerEntry:
    name: str
    factory: TrackerFactory
    vehicles: tuple[str, ...]  # the vehicle names it drives
    gains: type | None = None  # its gains dataclass
    description: str = ""


def _register(name: str, factory: Any) -> None:
    register_tracker(name, factory)


TRACKERS: Registry[TrackerEntry] = Registry("tracker", GROUPS["trackers"], _register)


def register_tracker(
    name: str,
    factory: Any,
    *,
    vehicles: tuple[str, ...] | None = None,
    gains: type | None = None,
    description: str | None = None,
    replace: bool = False,
) -> None:
    """Register a tracker for the vehicles it drives; keywords left out are read from the
    factory's attributes of the same names (what an entry point names)."""
    v = vehicles if vehicles is not None else getattr(factory, "vehicles", None)
    if not v:
        raise ValueError(f"tracker {name!r}: name the vehicles it drives (vehicles=(...))")
    g = gains if gains is not None else getattr(factory, "gains", None)
    if g is not None and not dataclasses.is_dataclass(g):
        raise TypeError(f"tracker {name!r}: gains must be a dataclass type, got {g!r}")
    doc = description if description is not None else getattr(factory, "description", None)
    doc = doc or (getattr(factory, "__doc__", None) or "").strip().split("\n")[0]
    TRACKERS.add(name, TrackerEntry(name, factory, tuple(v), g, doc), replace=replace)


def trackers_for(vehicle: str) -> list[TrackerEntry]:
    """The trackers that drive ``vehicle``, in registration order."""
    return [t for t in TRACKERS if vehicle in t.vehicles]


# --- the built-in trackers ------------------------------------------------------------------------


def _inversion(params: tr.PointMassParams, gains: None, options: TrackerOptions) -> Any:
    return tr.PointMassInversion(params)


def _indi(params: tr.PointMassParams, gains: None, options: TrackerOptions) -> Any:
    return tr.PointMassINDI(params)


def _geometric(params: Any, gains: tr.GeometricGains | None, options: TrackerOptions) -> Any:
    return tr.GeometricController(params, gains, period=options.period, hold=options.hold)


def _geometric_indi(params: Any, gains: tr.GeometricGains | None, options: TrackerOptions) -> Any:
    return tr.QuadrotorINDI(params, gains, period=options.period, hold=options.hold)


def _fully_actuated(params: tr.CyberShipParams, gains: tr.VesselGains | None, options: TrackerOptions) -> Any:
    g = gains if gains is not None else tr.VesselGains()
    return tr.FullyActuatedVessel(g.nominal(), g, heading=options.heading, layout=tr.thruster_layout(params, True))


def _underactuated(params: tr.CyberShipParams, gains: tr.VesselGains | None, options: TrackerOptions) -> Any:
    g = gains if gains is not None else tr.VesselGains()
    return tr.UnderactuatedVessel(g.nominal(), g, layout=tr.thruster_layout(params, False))


register_tracker("inversion", _inversion, vehicles=("point-mass",),
                 description="model inversion with gravity and drag compensation")
register_tracker("indi", _indi, vehicles=("point-mass",),
                 description="incremental: cancels the force the model does not know from the measured acceleration")
register_tracker("geometric", _geometric, vehicles=("quadrotor", "multirotor"), gains=tr.GeometricGains,
                 description="Lee et al.: thrust vector with drag feed-forward, attitude on SO(3) with the desired "
                             "rate fed forward, prioritised allocation")
register_tracker("geometric-indi", _geometric_indi, vehicles=("quadrotor", "multirotor"), gains=tr.GeometricGains,
                 description="the geometric controller with an incremental thrust vector")
register_tracker("fully-actuated", _fully_actuated, vehicles=("vessel",), gains=tr.VesselGains,
                 description="inversion of a nominal Fossen model (gains block) in the body frame, heading held "
                             "or facing the velocity, thrust allocation")
register_tracker("underactuated", _underactuated, vehicles=("vessel-underactuated",), gains=tr.VesselGains,
                 description="heading and surge follow the desired acceleration (astern to brake), thrust allocation")
