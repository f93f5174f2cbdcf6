"""The law of a scenario, from the law registry, and what the analysis says of it."""

from __future__ import annotations

from typing import Any, Protocol, cast

import numpy as np

from guidance.analysis import rigid_body_fit
from guidance.graph import FloatArray
from guidance.laws import Formation, Law
from guidance.motion import MotionParameters, predicted_speeds, predicted_velocities
from testbed.assemble.delay import delay_analysis
from testbed.assemble.sensing import context_bias
from testbed.config.schema import Scenario
from testbed.errors import InputError
from testbed.plugins.laws import LawContext, LawEntry, law_entry


class MovingLaw(Protocol):
    """What a law that declares ``has_motion`` exposes: its parameters and A_v (n, E)."""

    params: MotionParameters
    A_v: FloatArray


def range_bias(scn: Scenario, n: int) -> FloatArray | None:
    """(n,) m per agent that the law measures itself (a perfect network), or None."""
    b, where = context_bias(scn)
    if b is None:
        return None
    if isinstance(b, list):
        if len(b) != n:
            raise InputError(f"needs one value per agent ({n}), got {len(b)}", field=where)
        return np.asarray(b, dtype=np.float64)
    return np.full(n, float(b))


def build_law(scn: Scenario, formation: Formation) -> tuple[LawEntry, Law]:
    """The registered law of ``guidance.law`` built on ``formation``."""
    entry = law_entry(scn.guidance.law)
    context = LawContext(range_bias=range_bias(scn, formation.n))
    law = entry.factory(formation, scn.guidance, context)
    for attr in ("order", "has_estimator", "has_motion"):
        if getattr(law, attr, None) != getattr(entry, attr):
            raise TypeError(f"law {entry.name!r} is registered with {attr} {getattr(entry, attr)!r} but its factory "
                            f"built a law with {attr} {getattr(law, attr, None)!r}")
    return entry, law


def motion_of(entry: LawEntry, law: Law) -> MotionParameters | None:
    """The motion parameters of a law that has them."""
    if not entry.has_motion:
        return None
    if not (hasattr(law, "params") and hasattr(law, "A_v")):
        raise TypeError(f"law {entry.name!r} declares has_motion but has no params and A_v (see MovingLaw)")
    return cast(MovingLaw, law).params


def law_analysis(entry: LawEntry, law: Law, formation: Formation, params: Any, p0: FloatArray,
                 v0: FloatArray) -> dict[str, Any]:
    """The analysis keys a law contributes: its own (``entry.analyse``) and, for motion laws, the
    predicted steady speeds and rigid motion."""
    out: dict[str, Any] = {"estimator_bound": None, "assumption1": None, "predicted_speeds": None}
    if entry.analyse is not None:
        out.update(entry.analyse(formation, law, params, p0, v0))
    if entry.has_motion:
        moving = cast(MovingLaw, law)
        out["predicted_speeds"] = predicted_speeds(moving.A_v, formation.shape, formation.graph).tolist()
        vel = predicted_velocities(moving.A_v, formation.shape, formation.graph)
        fit = rigid_body_fit(formation.shape, vel)
        motion = {
            "centroid_velocity_body": fit.centroid_velocity.tolist(),
            "angular_velocity_body": fit.angular_velocity.tolist(),
            "centroid_speed": float(np.linalg.norm(fit.centroid_velocity)),
            "angular_speed": float(np.linalg.norm(fit.angular_velocity)),
            "mu": moving.params.mu.tolist(),
            "mu_tilde": moving.params.mu_tilde.tolist(),
        }
        if "acceleration_term_exact" in out:
            motion["acceleration_term_exact"] = out.pop("acceleration_term_exact")
        out["predicted_motion"] = motion
    out.update(delay_analysis(law))
    return out
