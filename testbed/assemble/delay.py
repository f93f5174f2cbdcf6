"""``analysis.delay_margin``: the predicted delay margin of a scenario's law (guidance.delay).

The built-in laws map onto :func:`guidance.delay.delay_margin`; a plugin law has no known
linearisation and gets null with the reason. ``analysis.delay`` holds the details.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from guidance.analysis import rigid_body_fit
from guidance.delay import DelayMargin, delay_margin
from guidance.laws import (
    FirstOrderGradientLaw,
    FirstOrderMotionLaw,
    GainEstimatorLaw,
    GradientLaw,
    Law,
    MotionLaw,
    VelocityEstimatorLaw,
)
from guidance.motion import predicted_velocities

_MISMATCH = ("with mismatches the desired shape is not an equilibrium (the formation settles distorted and "
             "moving): the margin is that of the mismatch-free linearisation, off by O(|mu| / d²)")
_ROTATING = ("the formation rotates: the prediction is at the desired shape in the world frame and neglects "
             "terms of order |omega| tau and |omega| / c1")
_NOT_RIGID = ("the motion parameters do not move the desired shape rigidly: there is no steady motion of it to "
              "linearise about")
_BIAS = "the range bias is left out of the linearisation"


def law_delay_margin(law: Law) -> DelayMargin | None:
    """The margin of a built-in law at its desired shape, None for a law it does not know."""
    if not isinstance(law, GradientLaw | FirstOrderGradientLaw | VelocityEstimatorLaw | GainEstimatorLaw
                      | MotionLaw | FirstOrderMotionLaw):
        return None
    f = law.formation
    notes: list[str] = []
    if law.range_bias is not None and np.any(law.range_bias != 0):
        notes.append(_BIAS)
    kind: dict[str, Any] = {}
    if isinstance(law, GradientLaw | FirstOrderGradientLaw):
        if np.any(f.mismatch != 0):
            notes.append(_MISMATCH)
        kind["order"] = law.order
    elif isinstance(law, VelocityEstimatorLaw):
        kind.update(estimator="velocity", estimator_sign=law.sign)
    elif isinstance(law, GainEstimatorLaw):
        kind.update(estimator="gain", kappa=law.kappa)
    else:
        A_v = law.A_v
        vel = predicted_velocities(A_v, f.shape, f.graph)
        fit = rigid_body_fit(f.shape, vel)
        if fit.residual > 1e-9 * max(1.0, float(np.abs(vel).max())):
            return DelayMargin(float("nan"), float("nan"), "none", 0, False, _NOT_RIGID)
        if float(np.linalg.norm(fit.angular_velocity)) > 1e-12:
            notes.append(_ROTATING)
        if isinstance(law, MotionLaw):
            kind.update(motion=law.A)
        else:
            kind.update(order=1, motion=A_v)
    return delay_margin(f.shape, f.graph, law.c1, law.c2, exact=not notes, note="; ".join(notes), **kind)


def delay_analysis(law: Law) -> dict[str, Any]:
    """The summary's ``delay_margin`` (s or null) and ``delay`` (details) keys."""
    dm = law_delay_margin(law)
    if dm is None:
        return {"delay_margin": None, "delay": {"note": f"law {law.name!r} has no known delayed linearisation"}}
    note = dm.note
    if dm.margin == float("inf"):
        note = "; ".join(x for x in ("no crossing: stable for every uniform latency", note) if x)
    return {"delay_margin": dm.margin if np.isfinite(dm.margin) else None,
            "delay": {"margin": dm.margin, "frequency": dm.frequency, "method": dm.method,
                      "zero_modes": dm.zero_modes, "exact": dm.exact, "note": note}}
