"""Vehicles by name: a :class:`~testbed.vehicles.base.VehicleKind` each, and its
default tracker (the first registered tracker that drives it, unless named)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from testbed.plugins.registry import GROUPS, Registry
from testbed.plugins.trackers import trackers_for
from testbed.vehicles.base import VehicleKind
from testbed.vehicles.multirotor import MultirotorKind
from testbed.vehicles.point_mass import PointMassKind
from testbed.vehicles.quadrotor import QuadrotorKind
from testbed.vehicles.vessel import UnderactuatedVesselKind, VesselKind


@dataclass(frozen=True)
class VehicleEntry:
    name: str
    kind: VehicleKind
    default_tracker: str | None = None  # None: the first registered tracker that drives it
    description: str = ""

    @property
    def tracker(self) -> str | None:
        """The tracker a scenario gets when it names none."""
        if self.default_tracker is not None:
            return self.default_tracker
        found = trackers_for(self.name)
        return found[0].name if found else None


def _register(name: str, kind: Any) -> None:
    register_vehicle(name, kind() if isinstance(kind, type) else kind)


VEHICLES: Registry[VehicleEntry] = Registry("vehicle", GROUPS["vehicles"], _register)


def register_vehicle(name: str, kind: VehicleKind, *, default_tracker: str | None = None,
                     description: str | None = None, replace: bool = False) -> None:
    """Register a vehicle kind under ``name`` (its ``kind.name`` should be the same)."""
    if getattr(kind, "name", name) != name:
        raise ValueError(f"vehicle {name!r}: its kind is named {kind.name!r}")
    doc = description if description is not None else (type(kind).__doc__ or "").strip().split("\n")[0]
    VEHICLES.add(name, VehicleEntry(name, kind, default_tracker, doc), replace=replace)


register_vehicle("point-mass", PointMassKind(), description="1 kg point mass, lagged thrust vector, thrust and tilt "
                 "limits, quadratic drag")
register_vehicle("quadrotor", QuadrotorKind(), description="1 kg X quadrotor, free joint, four rotors with motor "
                 "lag, thrust, reaction torque, rotor and fuselage drag, IMU")
register_vehicle("multirotor", MultirotorKind(), description="any MJCF multirotor (plant.model: a file, or "
                 "crazyflie, hexarotor): N >= 4 rotors read from the model, its mass and inertia")
register_vehicle("vessel", VesselKind(), description="3-DOF surface vessel, CyberShip II's full model (added "
                 "mass, cubic surge, couplings, x_g, Munk moment), four lagged thrusters, currents")
register_vehicle("vessel-underactuated", UnderactuatedVesselKind(), description="the same vessel with the stern "
                 "propellers only (surge force and yaw moment)")
