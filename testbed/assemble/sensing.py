"""The sensing of a scenario: perfect (the law sees the truth, as it always did) or per-link
:class:`~testbed.sensing.links.Links` checked against the formation and the law."""

from __future__ import annotations

from guidance.graph import FloatArray
from guidance.laws import Formation, Law, supports_view
from guidance.views import perfect_view, uses_relative_velocity
from testbed.config.schema import Scenario
from testbed.config.timing import rates
from testbed.errors import InputError
from testbed.sensing.links import Links, is_perfect, resolve, sensing_rng


def imperfect(scn: Scenario) -> bool:
    return not is_perfect(scn.sensing)


def context_bias(scn: Scenario) -> tuple[float | list[float] | None, str]:
    """The range bias the law measures itself (a perfect network) and its field, else None."""
    old = scn.sensors.range_bias
    new = scn.sensing.range_bias
    if old is not None and new is not None:
        raise InputError("give the range bias in sensing only (sensors is its earlier spelling)",
                         field="sensors.range_bias")
    if imperfect(scn):
        if old is not None:
            raise InputError("with an imperfect network the range bias belongs in sensing.range_bias",
                             field="sensors.range_bias")
        return None, "sensing.range_bias"
    return (old, "sensors.range_bias") if old is not None else (new, "sensing.range_bias")


def base_tick(scn: Scenario) -> tuple[float, int]:
    """(s, physics steps) of the network's base tick: every step on the ideal plant, every
    guidance period on vehicles."""
    k = rates(scn).guide if scn.groups else 1
    return k * scn.sim.dt, k


def build_links(scn: Scenario, formation: Formation, law: Law, p0: FloatArray, v0: FloatArray,
                file: str) -> Links | None:
    """None for a perfect network; else the links, after checking that the law can be evaluated
    per agent and that nothing else models the same sensors."""
    if not imperfect(scn):
        return None
    if scn.sensors.position_noise or scn.sensors.velocity_noise:
        raise InputError("with an imperfect network the noise belongs in sensing (position_noise, velocity_noise)",
                         field="sensors")
    if not supports_view(law):
        raise InputError(f"law {law.name} has no per-agent form (rates_view): it runs only on a perfect network "
                         "(see docs/sensing.md, 'Laws')", field="sensing")
    try:
        view = perfect_view(p0, v0, formation.graph, uses_relative_velocity(law))
        law.rates_view(view, law.initial_state())  # type: ignore[attr-defined]
    except ValueError as exc:
        raise InputError(str(exc), field="guidance") from None
    tick, _ = base_tick(scn)
    return resolve(scn, formation.graph, tick, sensing_rng(scn), file)


def sensing_warnings(law: Law, links: Links | None) -> list[str]:
    """Sensing fields that this law does not use."""
    if links is not None and links.relative_velocity_noise.any() and not uses_relative_velocity(law):
        return [f"sensing.relative_velocity_noise is not used: law {law.name} reads no relative velocities "
                "(only a law that declares uses_relative_velocity does)"]
    return []
