"""From a validated Scenario to a :class:`Built`: framework, law, initial state, fleet, analysis.

Checks what needs the framework (agent and edge counts, rigidity, law-specific data, vehicle
groups) and reports it as :class:`InputError` naming the scenario field and, when the scenario
came from a file, its line. Independent problems are reported together.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from testbed.assemble.built import Built
from testbed.assemble.expectations import check_expectations, skeleton_of
from testbed.assemble.fleet import build_fleet, fleet_warnings, ideal_plant_warnings
from testbed.assemble.formation import FormationCache, build_formation, rigidity_analysis, rigidity_error
from testbed.assemble.initial import initial_state
from testbed.assemble.law import build_law, law_analysis, motion_of
from testbed.assemble.sensing import build_links, sensing_warnings
from testbed.config.messages import line_of
from testbed.config.paths import parse_path
from testbed.config.schema import Scenario
from testbed.config.yaml_io import read_yaml
from testbed.errors import InputError, InputErrors
from testbed.plants.ideal.plant import compiled_form, why_not_compiled

T = TypeVar("T")


def build(scn: Scenario, file: str = "<scenario>", formations: FormationCache | None = None) -> Built:
    """Assemble and check everything; raises InputError (or InputErrors) naming the field and line.
    ``formations``: frameworks already built and analysed (a sweep's validation shares one)."""
    try:
        return _build(scn, file, formations)
    except InputError as exc:
        raise _located(exc, file) from None


def _located(exc: InputError, file: str) -> InputError:
    """Fill in the file of each error and, from the scenario file, its line."""
    errors = exc.errors if isinstance(exc, InputErrors) else [exc]
    for e in errors:
        e.file = e.file or file
    if all(e.line is not None or not e.field or e.file != file for e in errors) or not Path(file).is_file():
        return exc
    try:
        _, lines = read_yaml(Path(file))
    except InputError:
        return exc
    for e in errors:
        if e.line is None and e.field and e.file == file:
            try:
                e.line = line_of(lines, parse_path(e.field))
            except ValueError:
                continue
    return exc


def _collect(errors: list[InputError], step: Callable[[], T]) -> T | None:
    try:
        return step()
    except InputErrors as exc:
        errors.extend(exc.errors)
    except InputError as exc:
        errors.append(exc)
    return None


def _build(scn: Scenario, file: str, formations: FormationCache | None) -> Built:
    if formations is None:
        formation = build_formation(scn, file)
        analysis: dict[str, Any] = rigidity_analysis(formation)
    else:
        formation, analysis = formations.formation(scn, file)
    errors: list[InputError] = []
    if not analysis["rigid"] and not scn.formation.allow_flexible:
        errors.append(rigidity_error(scn, formation, analysis, file))
    rng = np.random.default_rng(scn.initial.seed)
    init_rng, rest_rng = rng.spawn(2)
    built_law = _collect(errors, lambda: build_law(scn, formation))
    state = _collect(errors, lambda: initial_state(scn, formation, init_rng))
    if errors or built_law is None or state is None:  # independent problems, reported together
        raise errors[0] if len(errors) == 1 else InputErrors(errors)
    entry, law = built_law
    p0, v0 = state
    analysis.update(law_analysis(entry, law, formation, scn.guidance, p0, v0))
    links = build_links(scn, formation, law, p0, v0, file)
    fleet = build_fleet(scn, law, formation.n)
    sim = scn.sim
    if fleet is None and sim.backend == "compiled" and compiled_form(law, sim.integrator, sim.backend) is None:
        raise InputError(f"sim.backend compiled is not available: {why_not_compiled(law, sim.integrator)}",
                         field="sim.backend")
    analysis["warnings"] = ideal_plant_warnings(scn) if fleet is None else fleet_warnings(scn, fleet, law, p0, v0)
    analysis["warnings"] += sensing_warnings(law, links)
    if scn.expect:  # the skeleton costs more than the rest of assembling (sweeps often clear expect)
        check_expectations(scn, skeleton_of(scn, formation, law, p0, v0, analysis, file), file)
    return Built(scn, formation, law, entry, p0, v0, analysis, rest_rng, motion_of(entry, law), fleet, file,
                 links)
