"""From a validated Scenario to the objects of a run: framework, law, initial state, analysis.

Checks what needs the framework (agent and edge counts, rigidity, law-specific data) and reports
it as :class:`InputError` naming the scenario field.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from guidance import shapes
from guidance.analysis import check_assumption1
from guidance.graph import FloatArray, Graph, GraphError
from guidance.laws import (
    FirstOrderGradientLaw,
    FirstOrderMotionLaw,
    Formation,
    GainEstimatorLaw,
    GradientLaw,
    Law,
    MotionLaw,
    VelocityEstimatorLaw,
)
from guidance.motion import MotionParameters, design_motion, predicted_speeds, predicted_velocities
from guidance.rigidity import check_rigidity, henneberg_2d, tetrahedral_insertion
from testbed.errors import InputError, InputErrors
from testbed.metrics import FREE, check_metric, ideal_plant_blocks, parse_metric_path, summary_skeleton
from testbed.scenario import MAX_AGENTS, Scenario, _line_of, read_yaml


@dataclass(frozen=True, eq=False)
class Built:
    """Everything a run needs that the scenario determines."""

    scenario: Scenario
    formation: Formation
    law: Law
    p0: FloatArray
    v0: FloatArray
    analysis: dict[str, Any]
    rng: np.random.Generator  # for what comes after the initial state (noise, wind)
    motion: MotionParameters | None
    file: str = "<scenario>"


def build_shape(scn: Scenario, file: str) -> shapes.Shape:
    spec = scn.formation.shape
    kind = spec.kind
    field = f"formation.shape.{kind}"
    try:
        if spec.polygon is not None:
            shape = shapes.regular_polygon(spec.polygon.sides, spec.polygon.side)
        elif spec.triangle is not None:
            shape = shapes.triangle(spec.triangle.side)
        elif spec.square is not None:
            shape = shapes.square(spec.square.side, diagonal=spec.square.diagonal)
        elif spec.tetrahedron is not None:
            shape = shapes.tetrahedron(spec.tetrahedron.side)
        elif spec.paper_hexagon is not None:
            shape = shapes.paper_hexagon(spec.paper_hexagon.side)
        elif spec.random is not None:
            rng = np.random.default_rng(spec.random.seed)
            if scn.dimension == 2:
                p, g = henneberg_2d(spec.random.agents, rng, side=spec.random.side)
            else:
                if spec.random.agents < 4:
                    raise ValueError("a random 3D framework needs at least 4 agents")
                p, g = tetrahedral_insertion(spec.random.agents, rng, side=spec.random.side)
            shape = shapes.Shape(p, g)
        else:
            assert spec.points is not None
            if len(spec.points) < 2:
                raise ValueError(f"a formation needs at least 2 agents; got {len(spec.points)} point(s)")
            if len(spec.points) > MAX_AGENTS:
                raise ValueError(f"at most {MAX_AGENTS} agents are supported, got {len(spec.points)} points")
            for i, row in enumerate(spec.points):
                if len(row) != scn.dimension:
                    raise InputError(f"point {i + 1} has {len(row)} coordinates but the dimension is {scn.dimension}",
                                     file=file, field=f"{field}[{i}]")
            shape = shapes.points(spec.points)
    except ValueError as exc:
        raise InputError(str(exc), file=file, field=field) from None
    if shape.dimension != scn.dimension:
        raise InputError(
            f"a {kind} is {shape.dimension}-dimensional but the scenario's dimension is {scn.dimension}",
            file=file,
            field="dimension",
        )
    pairs = shapes.coincident_pairs(shape.points)
    if pairs:
        a, b = pairs[0]
        raise InputError(f"agents {a + 1} and {b + 1} coincide in the desired shape", file=file, field=field)
    return shape


def check_incidence(B: list[list[int]], n: int, file: str) -> None:
    """Shape and entries of an incidence matrix given verbatim (rows agents, columns edges)."""
    field = "formation.incidence"
    if not B:
        raise InputError(f"the incidence matrix is empty; give one row per agent ({n}) and one column per edge",
                         file=file, field=field)
    width = len(B[0])
    for i, row in enumerate(B):
        if len(row) != width:
            raise InputError(f"row {i + 1} has {len(row)} columns but row 1 has {width}; every row needs one "
                             f"column per edge", file=file, field=f"{field}[{i}]")
    if width == 0:
        raise InputError("the incidence matrix has no columns; give one column per edge", file=file, field=field)
    if len(B) != n:
        raise InputError(f"the incidence matrix has {len(B)} rows but the shape has {n} agents (one row per agent)",
                         file=file, field=field)
    for i, row in enumerate(B):
        for k, x in enumerate(row):
            if x not in (-1, 0, 1):
                raise InputError(f"row {i + 1}, column {k + 1} is {x}; entries must be -1, 0 or +1",
                                 file=file, field=f"{field}[{i}]")
    seen: dict[tuple[int, int], int] = {}
    for k in range(width):
        col = [row[k] for row in B]
        plus = [i for i, x in enumerate(col) if x == 1]
        minus = [i for i, x in enumerate(col) if x == -1]
        if len(plus) != 1 or len(minus) != 1:
            raise InputError(f"column {k + 1} must hold exactly one +1 (tail) and one -1 (head); it has "
                             f"{len(plus)} +1 and {len(minus)} -1", file=file, field=field)
        pair = (min(plus[0], minus[0]), max(plus[0], minus[0]))
        if pair in seen:
            raise InputError(f"columns {seen[pair] + 1} and {k + 1} join the same agents ({pair[0] + 1} and "
                             f"{pair[1] + 1}): a duplicate edge", file=file, field=field)
        seen[pair] = k


def check_edges(edges: list[list[int]], n: int, file: str) -> None:
    """[tail, head] pairs numbered from 1: agents that exist, no loops, no edge twice."""
    seen: dict[tuple[int, int], int] = {}
    for k, (t, h) in enumerate(edges):
        field = f"formation.edges[{k}]"
        for a in (t, h):
            if not 1 <= a <= n:
                hint = " (agents are numbered from 1)" if a == 0 else ""
                raise InputError(f"edge {k + 1} [{t}, {h}] names agent {a}, but the shape has {n} agents (1 to {n})"
                                 f"{hint}", file=file, field=field)
        if t == h:
            raise InputError(f"edge {k + 1} joins agent {t} to itself", file=file, field=field)
        pair = (min(t, h), max(t, h))
        if pair in seen:
            raise InputError(f"edges {seen[pair] + 1} and {k + 1} join the same agents ({pair[0]} and {pair[1]}): "
                             f"a duplicate edge", file=file, field=field)
        seen[pair] = k


def build_graph(scn: Scenario, shape: shapes.Shape, file: str) -> Graph:
    f = scn.formation
    try:
        if f.incidence is not None:
            check_incidence(f.incidence, shape.n, file)
            graph = Graph.from_incidence(f.incidence)
            where = "formation.incidence"
        elif f.edges is not None:
            if not f.edges:
                raise InputError("the list is empty; give pairs such as [2, 1] (tail, head, agents numbered from 1)",
                                 file=file, field="formation.edges")
            check_edges(f.edges, shape.n, file)
            graph = Graph.from_edges(f.edges, shape.n, base=1)
            where = "formation.edges"
        else:
            graph = shape.graph
            where = "formation.shape"
            if graph.num_edges == 0:
                raise InputError("a shape given by points has no default edges; add formation.incidence or "
                                 "formation.edges", file=file, field="formation")
    except GraphError as exc:
        field = "formation.incidence" if f.incidence is not None else "formation.edges"
        if exc.index and f.edges is not None:
            field += f"[{exc.index[0]}]"
        raise InputError(str(exc), file=file, field=field) from None
    if graph.n != shape.n:
        raise InputError(
            f"the incidence matrix has {graph.n} rows (agents) but the shape has {shape.n} agents",
            file=file,
            field=where,
        )
    return graph


def build_formation(scn: Scenario, file: str) -> Formation:
    shape = build_shape(scn, file)
    graph = build_graph(scn, shape, file)
    mu = np.zeros(graph.num_edges)
    if scn.formation.mismatch is not None:
        if len(scn.formation.mismatch) != graph.num_edges:
            raise InputError(
                f"needs one value per edge ({graph.num_edges}), got {len(scn.formation.mismatch)}"
                f"{_edges_from(scn)}",
                file=file,
                field="formation.mismatch",
            )
        mu = np.asarray(scn.formation.mismatch, dtype=float)
    return Formation(graph, shape.points, mu)


def rigidity_analysis(formation: Formation) -> dict[str, Any]:
    rep = check_rigidity(formation.shape, formation.graph)
    return {
        "rigid": rep.infinitesimally_rigid,
        "minimally_rigid": rep.minimally_rigid,
        "rigidity_rank": rep.rank,
        "required_rank": rep.required_rank,
        "connected": rep.connected,
    }


def motion_parameters(scn: Scenario, formation: Formation, file: str) -> MotionParameters:
    spec = scn.guidance.motion
    if spec is None:
        raise InputError(f"law {scn.guidance.law} needs a motion block", file=file, field="guidance.motion")
    E = formation.graph.num_edges
    if not spec.designed:
        assert spec.mu is not None and spec.mu_tilde is not None
        for name, vec in (("mu", spec.mu), ("mu_tilde", spec.mu_tilde)):
            if len(vec) != E:
                raise InputError(f"needs one value per edge ({E}), got {len(vec)}{_edges_from(scn)}", file=file,
                                 field=f"guidance.motion.{name}")
        return MotionParameters(np.asarray(spec.mu, float), np.asarray(spec.mu_tilde, float))
    m = scn.dimension
    vel = np.zeros(m) if spec.velocity is None else np.asarray(spec.velocity, float)
    if vel.shape != (m,):
        raise InputError(f"needs {m} components (dimension {m}), got {vel.size}", file=file,
                         field="guidance.motion.velocity")
    w_raw = spec.angular_velocity
    if m == 2:
        if isinstance(w_raw, list):
            raise InputError("in 2D the angular velocity is a scalar (rad/s about +z)", file=file,
                             field="guidance.motion.angular_velocity")
        omega: Any = 0.0 if w_raw is None else float(w_raw)
    else:
        if w_raw is not None and not isinstance(w_raw, list):
            raise InputError("in 3D the angular velocity has 3 components", file=file,
                             field="guidance.motion.angular_velocity")
        omega = np.zeros(3) if w_raw is None else np.asarray(w_raw, float)
        if omega.shape != (3,):
            raise InputError(f"needs 3 components, got {omega.size}", file=file,
                             field="guidance.motion.angular_velocity")
    try:
        return design_motion(formation.shape, formation.graph, vel, omega)
    except ValueError as exc:
        raise InputError(str(exc), file=file, field="guidance.motion") from None


def build_law(scn: Scenario, formation: Formation, file: str) -> tuple[Law, MotionParameters | None]:
    g = scn.guidance
    E = formation.graph.num_edges
    mu_hat0 = None
    if g.mu_hat0 is not None:
        if len(g.mu_hat0) != E:
            raise InputError(f"needs one value per edge ({E}), got {len(g.mu_hat0)}{_edges_from(scn)}", file=file,
                             field="guidance.mu_hat0")
        mu_hat0 = np.asarray(g.mu_hat0, float)
    params = None
    bias = range_bias(scn, formation.n, file)
    common = {"c1": g.c1, "c2": g.c2, "range_bias": bias}
    law: Law
    try:
        if g.law == "gradient":
            law = GradientLaw(formation, **common)
        elif g.law == "estimator-velocity":
            law = VelocityEstimatorLaw(formation, **common, mu_hat0=mu_hat0, sign=float(g.estimator_sign))
        elif g.law == "estimator-gain":
            law = GainEstimatorLaw(formation, **common, kappa=1.0 if g.kappa is None else g.kappa, mu_hat0=mu_hat0)
        elif g.law == "motion":
            params = motion_parameters(scn, formation, file)
            assert g.motion is not None
            law = MotionLaw(formation, **common, params=params, acceleration_term=g.motion.acceleration_term)
        elif g.law == "first-order-gradient":
            law = FirstOrderGradientLaw(formation, **common)
        else:
            params = motion_parameters(scn, formation, file)
            law = FirstOrderMotionLaw(formation, **common, params=params)
    except ValueError as exc:
        raise InputError(str(exc), file=file, field="sensors.range_bias") from None
    return law, params


def range_bias(scn: Scenario, n: int, file: str) -> FloatArray | None:
    b = scn.sensors.range_bias
    if b is None:
        return None
    if isinstance(b, list):
        if len(b) != n:
            raise InputError(f"needs one value per agent ({n}), got {len(b)}", file=file, field="sensors.range_bias")
        return np.asarray(b, dtype=float)
    return np.full(n, float(b))


def initial_state(
    scn: Scenario, formation: Formation, rng: np.random.Generator, file: str
) -> tuple[FloatArray, FloatArray]:
    n, m = formation.n, formation.dimension
    spec = scn.initial
    pos = spec.positions
    if isinstance(pos, list):
        p0 = _explicit(pos, n, m, file, "initial.positions")
    elif hasattr(pos, "uniform"):
        p0 = rng.uniform(pos.uniform.low, pos.uniform.high, size=(n, m))
    else:
        around = pos.around_shape
        centre = np.zeros(m)
        if around.offset is not None:
            if len(around.offset) != m:
                raise InputError(f"needs {m} components (dimension {m}), got {len(around.offset)}", file=file,
                                 field="initial.positions.around_shape.offset")
            centre = np.asarray(around.offset, float)
        body = formation.shape - formation.shape.mean(axis=0)
        p0 = body + centre + rng.normal(0.0, around.sigma, size=(n, m))
    vel = spec.velocities
    if isinstance(vel, str):
        v0 = np.zeros((n, m))
    elif isinstance(vel, list):
        v0 = _explicit(vel, n, m, file, "initial.velocities")
    elif hasattr(vel, "random"):
        direction = rng.normal(size=(n, m))
        direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-300)
        v0 = direction * rng.uniform(0.0, vel.random.max_speed, size=(n, 1))
    else:
        v0 = rng.normal(0.0, vel.normal.sigma, size=(n, m))
    return p0, v0


def _explicit(rows: list[list[float]], n: int, m: int, file: str, field: str) -> FloatArray:
    if len(rows) != n:
        raise InputError(f"needs one row per agent ({n}), got {len(rows)}; the shape (formation.shape) has {n} agents",
                         file=file, field=field)
    for i, row in enumerate(rows):
        if len(row) != m:
            raise InputError(f"needs {m} coordinates (dimension {m}), got {len(row)}", file=file, field=f"{field}[{i}]")
    return np.asarray(rows, dtype=float)


def build(scn: Scenario, file: str) -> Built:
    """Build and check everything; raises InputError (or InputErrors) naming the field and line."""
    try:
        return _build(scn, file)
    except InputError as exc:
        raise _with_lines(exc, file) from None


def _with_lines(exc: InputError, file: str) -> InputError:
    """Fill in the line of each error from the scenario file (build errors know only the field)."""
    errors = exc.errors if isinstance(exc, InputErrors) else [exc]
    if all(e.line is not None or not e.field or e.file != file for e in errors):
        return exc
    try:
        _, lines = read_yaml(Path(file))
    except InputError:
        return exc
    for e in errors:
        if e.line is None and e.field and e.file == file:
            try:
                loc = parse_metric_path(e.field)
            except ValueError:
                continue
            e.line = _line_of(lines, loc)
    return exc


def _edges_from(scn: Scenario) -> str:
    f = scn.formation
    if f.incidence is not None:
        return " (the edges are the columns of formation.incidence)"
    if f.edges is not None:
        return " (the edges of formation.edges)"
    return f" (the edges of the {f.shape.kind}'s default graph)"


def _rigidity_error(scn: Scenario, formation: Formation, analysis: dict[str, Any], file: str) -> InputError:
    f = scn.formation
    where = "formation.incidence" if f.incidence is not None else "formation.edges" if f.edges is not None else \
        "formation"
    n, m, E = formation.n, formation.dimension, formation.graph.num_edges
    if not analysis["connected"]:
        what = "disconnected (some agents are not linked to the others)"
    else:
        what = (f"not infinitesimally rigid (rigidity rank {analysis['rigidity_rank']}, needs "
                f"{analysis['required_rank']})")
        if E < analysis["required_rank"]:
            what += f": {E} edges, and {n} agents in {m}D need at least {analysis['required_rank']}"
    return InputError(f"the framework is {what}; set formation.allow_flexible: true to run it anyway",
                      file=file, field=where)


def _build(scn: Scenario, file: str) -> Built:
    formation = build_formation(scn, file)
    analysis: dict[str, Any] = rigidity_analysis(formation)
    errors: list[InputError] = []
    if not analysis["rigid"] and not scn.formation.allow_flexible:
        errors.append(_rigidity_error(scn, formation, analysis, file))
    rng = np.random.default_rng(scn.initial.seed)
    init_rng, rest_rng = rng.spawn(2)
    steps: list[Any] = []
    for step in (lambda: build_law(scn, formation, file), lambda: initial_state(scn, formation, init_rng, file)):
        try:
            steps.append(step())
        except InputErrors as exc:
            errors.extend(exc.errors)
        except InputError as exc:
            errors.append(exc)
    if errors:  # independent problems, reported together
        raise errors[0] if len(errors) == 1 else InputErrors(errors)
    (law, params), (p0, v0) = steps
    analysis["estimator_bound"] = None
    if scn.guidance.law == "estimator-velocity":
        from guidance.analysis import estimator_error_bound
        from guidance.graph import relative_positions, squared_errors

        e0 = squared_errors(relative_positions(p0, formation.graph), formation.d2_head)
        analysis["estimator_bound"] = estimator_error_bound(
            formation.mismatch, law.initial_state(), v0, e0, scn.guidance.c2
        )
    analysis["assumption1"] = None
    if scn.guidance.law == "estimator-gain":
        a1 = check_assumption1(formation.shape, formation.graph, scn.guidance.c1, scn.guidance.c2)
        analysis["assumption1"] = {"hurwitz": a1.hurwitz, "max_real_eigenvalue": a1.max_real_eigenvalue}
    analysis["predicted_speeds"] = None
    if params is not None:
        from guidance.motion import velocity_matrix

        A_v = velocity_matrix(formation.graph, params)
        analysis["predicted_speeds"] = predicted_speeds(A_v, formation.shape, formation.graph).tolist()
        vel = predicted_velocities(A_v, formation.shape, formation.graph)
        from guidance.analysis import rigid_body_fit

        fit = rigid_body_fit(formation.shape, vel)
        analysis["predicted_motion"] = {
            "centroid_velocity_body": fit.centroid_velocity.tolist(),
            "angular_velocity_body": fit.angular_velocity.tolist(),
            "centroid_speed": float(np.linalg.norm(fit.centroid_velocity)),
            "angular_speed": float(np.linalg.norm(fit.angular_velocity)),
            "mu": params.mu.tolist(),
            "mu_tilde": params.mu_tilde.tolist(),
        }
        if isinstance(law, MotionLaw):
            analysis["predicted_motion"]["acceleration_term_exact"] = law.exact_distributed
    analysis["warnings"] = _ignored_fields(scn)
    built = Built(scn, formation, law, p0, v0, analysis, rest_rng, params, file)
    check_expectations(built)
    from testbed.vehicles import check_vehicles

    analysis["warnings"] += check_vehicles(built)
    return built


def check_expectations(built: Built) -> None:
    """Every ``expect`` metric names something summary.json will hold (checked before the run)."""
    scn = built.scenario
    if scn.plant == "ideal":
        blocks: dict[str, Any] | None = ideal_plant_blocks()
    else:  # a vehicle plant: its twin's block is a state block; its other blocks are its own
        twin = summary_skeleton(built, {})["final"]
        blocks = {"ideal": {k: twin[k] for k in twin if k not in ("max_error_norm", "within_estimator_bound",
                                                                   "steady")}, "": FREE}
    skeleton = summary_skeleton(built, blocks)
    errors = []
    for i, exp in enumerate(scn.expect):
        condition = next(c for c in ("equals", "near", "below", "above") if getattr(exp, c) is not None)
        problem = check_metric(skeleton, exp.metric, condition, scn.guidance.law)
        if problem is not None:
            errors.append(InputError(problem, file=built.file, field=f"expect[{i}].metric"))
    if errors:
        raise errors[0] if len(errors) == 1 else InputErrors(errors)


def _ignored_fields(scn: Scenario) -> list[str]:
    g = scn.guidance
    out = []
    if g.kappa is not None and g.law != "estimator-gain":
        out.append(f"guidance.kappa is used only by estimator-gain; law {g.law} ignores it")
    if g.motion is not None and g.law not in ("motion", "first-order-motion"):
        out.append(f"guidance.motion is used only by the motion laws; law {g.law} ignores it")
    if g.mu_hat0 is not None and not g.law.startswith("estimator"):
        out.append(f"guidance.mu_hat0 is used only by the estimator laws; law {g.law} ignores it")
    return out


__all__ = ["Built", "InputErrors", "build"]
