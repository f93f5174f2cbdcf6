"""Every malformed scenario gets exit code 2 and a message naming the file, the field and the line.

The corpus is ``tests/bad_inputs/*.yaml``: one malformed scenario per file, with a header comment

    # expect: fragment | another fragment     (each must appear in stderr)
    # line: 12                                (stderr names FILE:12; omitted where no line applies)

Each file goes through ``testbed validate`` and ``testbed run`` (in process, and for a few as a
subprocess of the console script). The expect-metric checks made before a run are also tested
against real summaries, so that the list of what summary.json holds cannot drift from it.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from testbed.api import run as run_scenario
from testbed.assemble.build import build
from testbed.cli.main import main
from testbed.config.catalog import find_scenario
from testbed.config.load import load_scenario
from testbed.metrics.skeleton import check_metric, ideal_plant_blocks, summary_skeleton

CORPUS = Path(__file__).parent / "bad_inputs"
FILES = sorted(CORPUS.glob("*.yaml"))
CATEGORIES = ("yaml", "type", "missing", "law", "integrator", "plant", "unknown", "incidence", "edges", "points",
              "count", "rigidity", "shape", "number", "rate", "metric", "expect", "sensing")


def header(path: Path) -> tuple[list[str], int | None]:
    """(fragments, line) from the file's header comment."""
    fragments: list[str] = []
    line = None
    for text in path.read_text(encoding="utf-8").splitlines():
        if not text.startswith("#"):
            break
        if text.startswith("# expect:"):
            fragments += [f.strip() for f in text[len("# expect:"):].split(" | ") if f.strip()]
        elif text.startswith("# line:"):
            line = int(text[len("# line:"):])
    return fragments, line


def _args(command: str, path: Path, out: Path) -> list[str]:
    if command == "validate":
        return ["validate", str(path)]
    return ["run", str(path), "--no-record", "--quiet", "--out", str(out)]


def _check(path: Path, code: int, err: str, out_dir: Path) -> None:
    fragments, line = header(path)
    assert code == 2, f"exit code {code}, stderr:\n{err}"
    assert "Traceback" not in err
    lines = [x for x in err.splitlines() if x.strip()]
    assert lines, "no message"
    for x in lines:  # every message names the file
        assert x.startswith(f"error: {path}"), f"a message that does not name the file: {x!r}"
    for fragment in fragments:
        assert fragment in err, f"missing {fragment!r} in:\n{err}"
    if line is not None:
        assert f"{path}:{line}:" in err, f"line {line} not named in:\n{err}"
    assert not out_dir.exists(), "an invalid scenario must not leave an output directory"


def test_corpus_is_large_and_every_file_states_what_it_expects() -> None:
    assert len(FILES) >= 45
    for path in FILES:
        fragments, _ = header(path)
        assert fragments, f"{path.name} has no '# expect:' header"
        assert path.name.split("-")[0] in CATEGORIES, f"{path.name}: unknown category"
    assert {p.name.split("-")[0] for p in FILES} == set(CATEGORIES)


@pytest.mark.parametrize("command", ["validate", "run"])
@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_bad_input_exits_2_naming_file_field_and_line(path: Path, command: str, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    out_dir = tmp_path / "out"
    code = main(_args(command, path, out_dir))
    out, err = capsys.readouterr()
    assert "Traceback" not in out
    _check(path, code, err, out_dir)


SUBPROCESS_CASES = ["yaml-unclosed-flow-mapping", "type-positions-scalar", "incidence-column-no-head",
                    "metric-agent-index-out-of-range", "rate-guidance-not-whole-steps", "yaml-duplicate-key"]


def _console_script() -> list[str]:
    script = Path(sys.executable).with_name("testbed")
    return [str(script)] if script.exists() else [sys.executable, "-m", "testbed.cli"]


@pytest.mark.parametrize("command", ["validate", "run"])
@pytest.mark.parametrize("stem", SUBPROCESS_CASES)
def test_console_script_exits_2_without_traceback(stem: str, command: str, tmp_path: Path) -> None:
    path = CORPUS / f"{stem}.yaml"
    out_dir = tmp_path / "out"
    env = {**os.environ, "COLUMNS": "80", "TERM": "dumb"}  # narrow: messages must not be wrapped or cut
    proc = subprocess.run([*_console_script(), *_args(command, path, out_dir)], capture_output=True, text=True,
                          timeout=300, env=env, cwd=tmp_path)
    assert "Traceback" not in proc.stdout
    _check(path, proc.returncode, proc.stderr, out_dir)


def test_validate_reports_every_file_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    bad = [CORPUS / "law-unknown.yaml", CORPUS / "incidence-bad-entry.yaml"]
    code = main(["validate", "paper/tetra-motion", *map(str, bad)])
    out, err = capsys.readouterr()
    assert code == 2
    assert "ok " in out and all(str(p) in err for p in bad)


def test_union_errors_collapse_to_one_message(capsys: pytest.CaptureFixture[str]) -> None:
    """pydantic reports a failed union once per branch; the user sees one message with the forms."""
    code = main(["validate", str(CORPUS / "type-velocities-word.yaml")])
    _, err = capsys.readouterr()
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "instance of" not in err and "RandomVelocities" not in err  # no pydantic class names


def test_set_override_errors_name_the_key(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["validate", "paper/tetra-motion", "--set", "initial.positions=5"])
    _, err = capsys.readouterr()
    assert code == 2 and "initial.positions: expected a list of [ x, y(, z) ] rows" in err


def test_user_text_is_not_read_as_markup(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "markup.yaml"
    path.write_text((CORPUS / "unknown-key-typo.yaml").read_text().replace("kapa:", "'[/]':"))
    code = main(["validate", str(path)])
    _, err = capsys.readouterr()
    assert code == 2 and "unknown key '[/]'" in err


# --- the expect metrics checked before a run agree with the summaries a run writes -----------------


def _leaves(x: Any, path: str = "") -> list[tuple[str, Any]]:
    if isinstance(x, dict):
        return [leaf for k, v in x.items() for leaf in _leaves(v, f"{path}.{k}" if path else k)]
    if isinstance(x, list) and x:
        return [leaf for i, v in enumerate(x) for leaf in _leaves(v, f"{path}[{i}]")]
    return [(path, x)]


def _condition(value: Any) -> str:
    return "equals" if isinstance(value, bool | str) else "below"


@pytest.mark.parametrize("scenario", ["paper/tetra-motion", "paper/tetra-estimator", "paper/hexagon-est2",
                                      "paper/star-proposition"])
def test_every_summary_value_passes_the_up_front_metric_check(scenario: str, tmp_path: Path) -> None:
    outcome = run_scenario(scenario, overrides=["sim.duration=0.2", "expect=[]"], out=str(tmp_path / "o"),
                           record=False)
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    path = find_scenario(scenario)
    scn, _ = load_scenario(path, ["sim.duration=0.2", "expect=[]"])
    b = build(scn, str(path))
    skeleton = summary_skeleton(scn, b.formation, b.law, b.p0, b.v0, b.analysis, b.file, ideal_plant_blocks())
    checked = 0
    for metric, value in _leaves(summary):
        top = re.split(r"[.\[]", metric)[0]
        if top in ("expect", "passed") or value is None or (isinstance(value, list) and not value):
            continue
        problem = check_metric(skeleton, metric, _condition(value), scn.guidance.law)
        assert problem is None, f"{metric} is in summary.json but the check says: {problem}"
        checked += 1
    assert checked > 40
    # and the skeleton has nothing the summary lacks (failure only appears when a run stops early)
    for metric, _ in _leaves(skeleton):
        if metric.startswith(("failure", "expect", "passed")) or metric == "" or metric.startswith("analysis.warnings"):
            continue
        cur: Any = summary
        for part in re.findall(r"[^.\[\]]+", metric):
            cur = cur[int(part)] if part.isdigit() else cur[part]
    assert outcome.summary["status"] == "completed"
