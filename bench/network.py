"""What the network costs: an imperfect network against a perfect one, side by side in one run.

Random minimally rigid 3D frameworks of n agents (the closed-loop bench's scenarios), gradient
law. "lossy": latency 0.02 s, 30 % dropout, 1 cm noise, 2° heading errors, asynchronous clocks
(random phases). Timed: the plant advancing over the whole run (building is not timed).

- ideal plant, n = 4 and 100, dt 1 ms, 2 s: compiled RK4 (perfect) against the compiled
  held-input plant with the network (lossy);
- quadrotors (3D) and vessels (2D), n = 100, 1 s: the vehicle plant with and without the network;
- "perfect network": the scenario with an explicit default ``sensing`` block against none
  (the same plant is built: what the check costs).
"""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.table import Table

from bench.closed_loop import scenario_dict
from bench.common import interleaved_ratio

LOSSY = {"latency": 0.02, "dropout": 0.3, "position_noise": 0.01, "heading_error": 0.035,
         "clock": {"random_phase": True, "rate": 500}}


def _plant(data: dict[str, Any]) -> tuple[Any, int]:
    from testbed.assemble.build import build
    from testbed.config.load import validate
    from testbed.config.timing import total_steps

    built = build(validate(data, "<bench network>"))
    return built, total_steps(built.scenario)


def _runner(data: dict[str, Any]) -> Any:
    from testbed.api import plant_of

    built, steps = _plant(data)

    def once() -> None:
        plant_of(built).advance_to(steps)

    return once


def _case(vehicle: str | None, n: int, duration: float, sensing: dict[str, Any] | None) -> dict[str, Any]:
    d = scenario_dict(vehicle or "quadrotor", n, duration)
    if vehicle == "vessel":  # surface vessels: a planar framework at sea level
        d["dimension"] = 2
        d["initial"]["positions"]["around_shape"]["offset"] = [0.0, 0.0]
    if vehicle is None:
        d["plant"] = "ideal"
        d.pop("tracking")
        d["guidance"].pop("rate")
        d["sim"]["integrator"] = "rk4"
    if sensing is not None:
        d["sensing"] = sensing
    return d


def run(quick: bool, console: Console) -> dict[str, Any]:
    repeats = 3 if quick else 5
    rows: list[tuple[str, float, float, float]] = []
    out: dict[str, Any] = {}
    for label, vehicle, n, duration in (("ideal n=4", None, 4, 2.0), ("ideal n=100", None, 100, 2.0),
                                        ("quadrotors n=100", "quadrotor", 100, 0.5 if quick else 1.0),
                                        ("vessels n=100", "vessel", 100, 0.5 if quick else 1.0)):
        perfect = _runner(_case(vehicle, n, duration, None))
        lossy_case = _case(vehicle, n, duration, LOSSY)
        if vehicle is not None:
            lossy_case["sensing"] = {**LOSSY, "clock": {"random_phase": True}}
        lossy = _runner(lossy_case)
        a, b, r = interleaved_ratio(lossy, perfect, repeats)
        rows.append((f"{label}: lossy / perfect", a, b, r))
        out[f"network_lossy_vs_perfect_{label.replace(' ', '_').replace('=', '')}"] = r
    explicit = _runner(_case(None, 100, 2.0, {}))
    none = _runner(_case(None, 100, 2.0, None))
    a, b, r = interleaved_ratio(explicit, none, repeats)
    rows.append(("ideal n=100: sensing {} / no sensing block", a, b, r))
    out["network_perfect_vs_none_ideal_n100"] = r
    t = Table(title="network cost (median of interleaved repeats)")
    for col in ("case", "ours s", "reference s", "ratio"):
        t.add_column(col, justify="right")
    for label, x, y, ratio in rows:
        t.add_row(label, f"{x:.3f}", f"{y:.3f}", f"{ratio:.2f}x")
    console.print(t)
    return out


if __name__ == "__main__":
    run(True, Console())
