"""What a vehicle plant is made of: groups of agents on one vehicle kind under one tracker."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from testbed.config.schema import VehicleSpec
from testbed.config.timing import Rates
from testbed.plants.vehicles.own_state import OwnStateConfig
from testbed.plugins.trackers import TrackerEntry
from testbed.plugins.vehicles import VehicleEntry
from testbed.vehicles.base import SceneInfo


@dataclass(frozen=True, eq=False)
class Group:
    """Agents on one vehicle kind under one tracker.

    agents: (k,) 0-based agent numbers in scenario order. ``tracker`` is what the plant calls
    (the vehicle's tracker wrapped in a velocity loop for first-order laws, in an altitude hold for
    flying vehicles of a planar formation); ``vehicle_tracker`` the vehicle's own.
    ``field`` locates the group in the scenario ("plant" or "plant[i]"). ``kind`` is the vehicle
    kind its agents are in the world (the registered one, or for a model-based vehicle the kind
    bound to the group's model file).
    """

    spec: VehicleSpec
    vehicle: VehicleEntry
    tracker_entry: TrackerEntry
    agents: np.ndarray
    field: str
    params: Any
    tracker: Any
    vehicle_tracker: Any
    kind: Any = None
    own_state: OwnStateConfig | None = None  # None: the trackers read the truth

    @property
    def world_kind(self) -> Any:
        """The VehicleKind of the group's agents in the world."""
        return self.kind if self.kind is not None else self.vehicle.kind

    @property
    def altitude(self) -> float:
        """The held altitude of a flying group in a planar formation, m."""
        return self.spec.altitude if self.spec.altitude is not None else DEFAULT_ALTITUDE


DEFAULT_ALTITUDE = 2.0  # m, flying agents of a planar formation


@dataclass(frozen=True, eq=False)
class Fleet:
    """The vehicle groups of a run, its multi-rate periods and its medium."""

    groups: tuple[Group, ...]
    rates: Rates
    medium: str
    scene: SceneInfo
