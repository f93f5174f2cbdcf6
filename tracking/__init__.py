"""Per-vehicle tracking controllers: desired accelerations (or velocities) -> actuator commands.

Pure numpy, vectorised over all agents of one vehicle kind; no MuJoCo here. The parameter
dataclasses' defaults equal the MJCF models in models/.
"""

from tracking.base import (
    GRAVITY,
    BoolArray,
    FloatArray,
    PlanarState,
    RigidBodyState,
    State,
    Tracker,
    TrackerOutput,
)
from tracking.cybership import CyberShipParams, ThrusterLayout, thruster_layout
from tracking.own_state import FixParams, ImuParams, OwnStateFilter
from tracking.point_mass import PointMassINDI, PointMassInversion, PointMassParams, limit_thrust_vector
from tracking.quadrotor import (
    GeometricController,
    GeometricGains,
    QuadrotorINDI,
    QuadrotorParams,
    allocation_matrix,
    mix,
    mixer_matrix,
)
from tracking.thrusters import allocate as allocate_thrusters
from tracking.velocity_loop import AltitudeHold, VelocityLoop
from tracking.vessel import FullyActuatedVessel, HeadingGains, UnderactuatedVessel, VesselGains, VesselParams

__all__ = [
    "GRAVITY",
    "AltitudeHold",
    "BoolArray",
    "CyberShipParams",
    "FixParams",
    "FloatArray",
    "FullyActuatedVessel",
    "GeometricController",
    "GeometricGains",
    "HeadingGains",
    "ImuParams",
    "OwnStateFilter",
    "PlanarState",
    "PointMassINDI",
    "PointMassInversion",
    "PointMassParams",
    "QuadrotorINDI",
    "QuadrotorParams",
    "RigidBodyState",
    "State",
    "ThrusterLayout",
    "Tracker",
    "TrackerOutput",
    "UnderactuatedVessel",
    "VelocityLoop",
    "VesselGains",
    "VesselParams",
    "allocate_thrusters",
    "allocation_matrix",
    "limit_thrust_vector",
    "mix",
    "mixer_matrix",
    "thruster_layout",
]
