"""Surface vessels: CyberShip II's full model (:class:`tracking.CyberShipParams`) on planar joints.

In a world, a vessel is MuJoCo's bare hull (rigid mass and yaw inertia on slide x, slide y, hinge
yaw; no MuJoCo actuators, damping or fluid forces): its thrusters and hydrodynamics are applied
per physics step by the compiled hull kernel (:mod:`testbed.plants.vehicles.hulls`). Ctrl
layouts (thruster thrusts, N): ``vessel`` stern_port, stern_starboard, bow_tunnel, stern_tunnel;
``vessel-underactuated`` stern_port, stern_starboard.

The standalone MJCF files (models/vessel/) realise a diagonal approximation with MuJoCo's own
elements for viewing or use without the testbed; :func:`vessel_hydrodynamics` computes their
numbers from :class:`tracking.VesselParams`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from testbed.vehicles.base import MODELS_DIR, ROOT_BODY, FloatArray, KindIndex, SceneInfo, fluid_guard
from tracking import CyberShipParams, PlanarState, ThrusterLayout, VesselParams, thruster_layout


@dataclass(frozen=True)
class VesselHydrodynamics:
    """How VesselParams are realised in MuJoCo at a given medium density and viscosity.

    Quadratic surge and sway damping come from MuJoCo's inertia-box fluid model, which applies
    -2 rho r_j r_k |v_i| v_i along each body axis (and -rho r_z (r_x^4 + r_y^4) |r| r / 2 in yaw),
    r being the half-sizes of the body's equivalent inertia box. The box is chosen through the
    body inertia (Ixx, Iyy do not affect a planar vessel otherwise) and, where needed, by moving
    part of the mass and yaw inertia into joint armature (exact: the planar joints are world x, y
    and yaw, and the mass is isotropic). Linear damping: body-frame site dampers (surge, sway,
    exact) and the yaw hinge's damping, both net of the fluid model's viscous terms.

    body_mass: kg. body_inertia: (Ixx, Iyy, Izz) kg m^2. slide_armature: kg on joints x and y.
    yaw_armature: kg m^2. damper: (surge, sway) N s/m, the site dampers' coefficients.
    yaw_damping: (linear N m s, quadratic N m s^2) of the hinge. semi_axes: inertia box (m).
    """

    body_mass: float
    body_inertia: tuple[float, float, float]
    slide_armature: float
    yaw_armature: float
    damper: tuple[float, float]
    yaw_damping: tuple[float, float]
    semi_axes: tuple[float, float, float]


def vessel_hydrodynamics(params: VesselParams, density: float, viscosity: float = 0.0) -> VesselHydrodynamics:
    """MJCF numbers that make MuJoCo's vessel equal the Fossen model of ``params`` (see above)."""
    m, iz = params.mass, params.inertia_z
    du, dv, dr = params.linear_damping
    duu, dvv, drr = params.quadratic_damping
    if density <= 0.0 or duu <= 0.0 or dvv <= 0.0:
        raise ValueError(
            "vessels need density > 0 and positive surge and sway quadratic damping "
            f"(got density {density}, quadratic_damping {params.quadratic_damping})"
        )
    q = duu / dvv  # r_y / r_x
    if drr > 0.0:
        rx = (4.0 * drr / (dvv * (1.0 + q**4))) ** (1.0 / 3.0)
        body_mass = min(m, 3.0 * iz / (rx**2 * (1.0 + q**2)))
    else:
        body_mass = m
        rx = math.sqrt(3.0 * iz / (m * (1.0 + q**2)))
    ry = q * rx
    rz = dvv / (2.0 * density * rx)
    body_izz = body_mass * rx**2 * (1.0 + q**2) / 3.0
    yaw_quadratic = drr - 0.5 * density * rz * (rx**4 + ry**4)  # hinge share of N_|r|r
    if abs(yaw_quadratic) < 1e-12 * max(drr, 1.0):
        yaw_quadratic = 0.0  # the fluid model supplies all of it (rounding)
    r_eq = (rx + ry + rz) / 3.0
    viscous_linear = 6.0 * math.pi * viscosity * r_eq
    viscous_yaw = 8.0 * math.pi * viscosity * r_eq**3
    return VesselHydrodynamics(
        body_mass=body_mass,
        body_inertia=(body_mass / 3.0 * (ry**2 + rz**2), body_mass / 3.0 * (rx**2 + rz**2), body_izz),
        slide_armature=m - body_mass,
        yaw_armature=max(iz - body_izz, 0.0),
        damper=(du - viscous_linear, dv - viscous_linear),
        yaw_damping=(dr - viscous_yaw, yaw_quadratic),
        semi_axes=(rx, ry, rz),
    )


class VesselKind:
    """The fully actuated vessel (stern pair, bow and stern tunnel thrusters)."""

    name = "vessel"
    params_type = CyberShipParams
    mjcf = MODELS_DIR / "vessel" / "vessel.xml"
    medium = "sea"
    planar = True
    flying = False
    uses_fluid = False  # the hull kernel computes the hydrodynamics
    fully_actuated = True
    joints = ("x", "y", "yaw")
    actuators: tuple[str, ...] = ("stern_port", "stern_starboard", "bow_tunnel", "stern_tunnel")
    sensors: tuple[str, ...] = ()

    def check(self, params: CyberShipParams, scene: SceneInfo) -> None:
        params.check()

    def apply(self, spec: mujoco.MjSpec, params: CyberShipParams, scene: SceneInfo) -> None:
        for act in list(spec.actuators):
            spec.delete(act)
        for item in list(spec.sensors):
            spec.delete(item)
        body = spec.body(ROOT_BODY)
        body.mass = params.mass
        # Ixx, Iyy only keep the body valid (no roll or pitch joint)
        body.inertia = [params.inertia_z, params.inertia_z, params.inertia_z]
        body.ipos = [0.0, 0.0, 0.0]
        for name in self.joints:
            joint = spec.joint(name)
            joint.armature = 0.0
            joint.damping = [0.0, 0.0, 0.0]
        fluid_guard(body, scene)

    def hull_layout(self, params: CyberShipParams) -> ThrusterLayout:
        """The thrusters the hull kernel drives (the ctrl layout)."""
        return thruster_layout(params, self.fully_actuated)

    def initial_state(self, p0: FloatArray, v0: FloatArray, yaw0: FloatArray) -> tuple[FloatArray, FloatArray]:
        n = p0.shape[0]
        return (np.column_stack([np.zeros((n, 2)), yaw0]),  # slide joints: offsets from the base
                np.column_stack([v0[:, :2], np.zeros(n)]))

    def hover_ctrl(self, params: CyberShipParams) -> None:
        return None

    def read_state(self, data: mujoco.MjData, index: KindIndex, gravity: FloatArray) -> PlanarState:
        qpos = data.qpos[index.qpos]
        qvel = data.qvel[index.qvel]
        yaw = qpos[:, 2]
        c, s = np.cos(yaw), np.sin(yaw)
        body_velocity = np.stack(
            [c * qvel[:, 0] + s * qvel[:, 1], -s * qvel[:, 0] + c * qvel[:, 1], qvel[:, 2]], axis=1
        )
        forces = data.actuator_force if index.forces is None else index.forces
        return PlanarState(
            position=index.base[:, :2] + qpos[:, :2],
            yaw=yaw,
            body_velocity=body_velocity,
            acceleration=data.qacc[index.qvel[:, :2]],
            actuator_force=forces[index.ctrl],
        )

    def positions(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        out = np.empty((index.agents.shape[0], 3))
        out[:, :2] = index.base[:, :2] + data.qpos[index.qpos[:, :2]]
        out[:, 2] = index.base[:, 2]
        return out

    def velocities(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        out = np.zeros((index.agents.shape[0], 3))
        out[:, :2] = data.qvel[index.qvel[:, :2]]
        return out

    def acceleration_limits(self, params: CyberShipParams, tracker: Any) -> tuple[float, float]:
        layout = thruster_layout(params, self.fully_actuated)
        a = float(layout.high[layout.direction[:, 0] > 0].sum()) / float(params.mass_matrix()[0, 0])
        return a, a


class UnderactuatedVesselKind(VesselKind):
    """The same hull with the stern pair only (surge force and yaw moment)."""

    name = "vessel-underactuated"
    mjcf = MODELS_DIR / "vessel" / "vessel_underactuated.xml"
    fully_actuated = False
    actuators = ("stern_port", "stern_starboard")
