"""Every ``expect`` metric of a scenario names something its summary.json will hold (checked
before the run, against the summary's skeleton)."""

from __future__ import annotations

from typing import Any

from guidance.graph import FloatArray
from guidance.laws import Formation, Law
from testbed.assemble.sensing import imperfect
from testbed.config.schema import Scenario
from testbed.errors import InputError, InputErrors
from testbed.metrics.skeleton import FREE, check_metric, ideal_plant_blocks, summary_skeleton

# the summary's ``network`` block under an imperfect network (testbed.sensing.network.Network.summary)
NETWORK_BLOCK: dict[str, Any] = {"delivered_fraction": 1.0, "mean_age": 0.0, "max_age": 0.0, "measurements": 0,
                                 "lost_edges": FREE, "out_of_range_at_end": 0}


def skeleton_of(scn: Scenario, formation: Formation, law: Law, p0: FloatArray, v0: FloatArray,
                analysis: dict[str, Any], file: str) -> dict[str, Any]:
    """The summary's skeleton; a vehicle plant adds the twin's ``ideal`` state block and blocks of
    its own (any name goes there until the run)."""
    if not scn.groups:
        blocks: dict[str, Any] = ideal_plant_blocks()
        if imperfect(scn):
            blocks["network"] = NETWORK_BLOCK
    else:
        twin = summary_skeleton(scn, formation, law, p0, v0, analysis, file, {})["final"]
        blocks = {"ideal": {k: twin[k] for k in twin if k not in ("max_error_norm", "within_estimator_bound",
                                                                   "steady")}, "": FREE}
        if imperfect(scn):
            blocks["network"] = NETWORK_BLOCK
    return summary_skeleton(scn, formation, law, p0, v0, analysis, file, blocks)


def check_expectations(scn: Scenario, skeleton: dict[str, Any], file: str) -> None:
    errors = []
    for i, exp in enumerate(scn.expect):
        problem = check_metric(skeleton, exp.metric, exp.condition, scn.guidance.law)
        if problem is not None:
            errors.append(InputError(problem, file=file, field=f"expect[{i}].metric"))
    if errors:
        raise errors[0] if len(errors) == 1 else InputErrors(errors)
