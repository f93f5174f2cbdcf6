"""The framework of a scenario: the desired shape, the sensing graph, the mismatches, and rigidity.

Checks what needs the shape (counts, coincident agents, incidence entries, rigidity) and reports
it as :class:`InputError` naming the scenario field.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from guidance import shapes
from guidance.graph import FloatArray, Graph, GraphError
from guidance.laws import Formation
from guidance.rigidity import check_rigidity, henneberg_2d, tetrahedral_insertion
from testbed.config.schema import Scenario
from testbed.errors import InputError
from testbed.fields import MAX_AGENTS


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
    return with_mismatch(scn, shape.points, build_graph(scn, shape, file), file)


def with_mismatch(scn: Scenario, points: FloatArray, graph: Graph, file: str) -> Formation:
    mu = np.zeros(graph.num_edges)
    if scn.formation.mismatch is not None:
        if len(scn.formation.mismatch) != graph.num_edges:
            raise InputError(
                f"needs one value per edge ({graph.num_edges}), got {len(scn.formation.mismatch)}"
                f"{edges_from(scn)}",
                file=file,
                field="formation.mismatch",
            )
        mu = np.asarray(scn.formation.mismatch, dtype=float)
    return Formation(graph, points, mu)


@dataclass
class FormationCache:
    """Shapes, graphs and rigidity analyses of the frameworks seen so far, keyed by what they depend
    on (``dimension`` and ``formation`` without its mismatches): the runs of a sweep that vary seeds,
    gains, rates or mismatches build and analyse their framework once. Only successes are kept, so
    a run with a bad framework is refused as it would be without the cache."""

    frameworks: dict[str, tuple[FloatArray, Graph, dict[str, Any]]] = field(default_factory=dict)

    def formation(self, scn: Scenario, file: str) -> tuple[Formation, dict[str, Any]]:
        """The scenario's formation and a fresh copy of its rigidity analysis."""
        spec = scn.formation.model_dump(mode="json", exclude={"mismatch"})
        key = json.dumps([scn.dimension, spec], sort_keys=True)
        hit = self.frameworks.get(key)
        if hit is None:
            formation = build_formation(scn, file)
            hit = (formation.shape, formation.graph, rigidity_analysis(formation))
            self.frameworks[key] = hit
            return formation, dict(hit[2])
        points, graph, analysis = hit
        return with_mismatch(scn, points, graph, file), dict(analysis)


def rigidity_analysis(formation: Formation) -> dict[str, Any]:
    rep = check_rigidity(formation.shape, formation.graph)
    return {
        "rigid": rep.infinitesimally_rigid,
        "minimally_rigid": rep.minimally_rigid,
        "rigidity_rank": rep.rank,
        "required_rank": rep.required_rank,
        "connected": rep.connected,
    }


def edges_from(scn: Scenario) -> str:
    f = scn.formation
    if f.incidence is not None:
        return " (the edges are the columns of formation.incidence)"
    if f.edges is not None:
        return " (the edges of formation.edges)"
    return f" (the edges of the {f.shape.kind}'s default graph)"


def rigidity_error(scn: Scenario, formation: Formation, analysis: dict[str, Any], file: str) -> InputError:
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
