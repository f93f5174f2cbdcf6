"""What assembling a scenario yields: everything a run needs that the scenario determines."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from guidance.graph import FloatArray
from guidance.laws import Formation, Law
from guidance.motion import MotionParameters
from testbed.config.schema import Scenario
from testbed.plants.vehicles.fleet import Fleet
from testbed.plugins.laws import LawEntry
from testbed.sensing.links import Links


@dataclass(frozen=True, eq=False)
class Built:
    """Everything a run needs that the scenario determines.

    p0, v0: (n, m) initial positions (m) and velocities (m/s). rng: for what comes after the
    initial state (noise, wind). fleet: None for the ideal plant.
    """

    scenario: Scenario
    formation: Formation
    law: Law
    law_entry: LawEntry
    p0: FloatArray
    v0: FloatArray
    analysis: dict[str, Any]
    rng: np.random.Generator
    motion: MotionParameters | None
    fleet: Fleet | None
    file: str = "<scenario>"
    links: Links | None = None  # the network's links; None: a perfect network
