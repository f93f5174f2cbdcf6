"""The plant of a run: the ideal integrators, or the vehicle fleet of the scenario."""

from __future__ import annotations

import numpy as np

from guidance.graph import FloatArray
from guidance.laws import Law, PerAgentLaw
from guidance.views import uses_relative_velocity
from testbed.config.schema import Scenario
from testbed.plants.base import Plant
from testbed.plants.ideal.plant import IdealPlant
from testbed.plants.ideal.sampled import SampledIdealPlant
from testbed.plants.vehicles.fleet import Fleet
from testbed.plants.vehicles.plant import VehiclePlant
from testbed.sensing.links import Links, sensing_rng
from testbed.sensing.network import Network


def make_plant(scn: Scenario, law: Law, p0: FloatArray, v0: FloatArray, fleet: Fleet | None,
               rng: np.random.Generator, links: Links | None = None) -> Plant:
    """The plant of a run (everything was checked when the scenario was assembled): the vehicle
    fleet when there is one, else the ideal integrators of ``sim`` (held inputs under an
    imperfect network, ``links``)."""
    network = None
    if links is not None:
        v0_net = v0 if uses_relative_velocity(law) else None  # a velocity history only for a law that reads it
        network = Network(links, law.formation.graph, p0, sensing_rng(scn).spawn(1)[0], v0=v0_net)
    if fleet is not None:
        return VehiclePlant(scn, law, p0, v0, fleet, rng, network)
    sim = scn.sim
    if network is not None:
        assert isinstance(law, PerAgentLaw)
        return SampledIdealPlant(law, p0, v0, sim.dt, network)
    return IdealPlant(law, p0, v0, sim.dt, sim.integrator, sim.duration, sim.rtol, sim.atol, sim.backend)
