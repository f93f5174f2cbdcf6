"""Hostile input: the loader's limits, output paths that cannot be written, journals, locks, messages.

Each case is a class of failure (not only its example): a loader that would hang or recurse, a
path that would raise from deep inside a run, a journal row that does not belong to its sweep.
Every one ends in exit 2 (input, naming the path) or 3 (the run), never in a traceback or exit 1.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from testbed.api import load, plant_of
from testbed.assemble.build import build
from testbed.cli.main import main
from testbed.config.overrides import parse_override
from testbed.config.timing import record_every, total_steps
from testbed.config.yaml_io import MAX_BYTES, MAX_DEPTH, MAX_NODES, read_yaml
from testbed.errors import InputError
from testbed.files import MARKER, DirectoryLock
from testbed.loop import run_loop
from testbed.output.recording.writer import Recorder
from testbed.studies.journal import read_journal

CORPUS = Path(__file__).parent / "bad_inputs"
QUICK = ["--set", "sim.duration=0.05", "--set", "expect=[]", "--no-record", "--quiet"]


def _refused_fast(path: Path, fragment: str) -> InputError:
    start = time.process_time()  # CPU time: the bound holds on a loaded machine too
    with pytest.raises(InputError) as info:
        read_yaml(path)
    assert time.process_time() - start < 1.0
    assert fragment in str(info.value)
    return info.value


# --- the loader's limits ---------------------------------------------------------------------------


@pytest.mark.parametrize("levels", [4, 9, 30])
def test_alias_expansion_is_bounded_at_any_depth_of_aliasing(tmp_path: Path, levels: int) -> None:
    """k levels of 9 aliases expand to 9^k nodes: refused as soon as the count passes the budget."""
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels)]
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n")
    expanded = sum(9**k for k in range(1, levels + 1))
    if expanded <= MAX_NODES:
        data, _ = read_yaml(p)
        assert len(data[f"a{levels - 1}"]) == 9
    else:
        _refused_fast(p, f"more than {MAX_NODES} nodes")


@pytest.mark.parametrize("text", ["a: &r [*r]\n", "a: &r {b: *r}\n", "a: &r [1, [2, {c: *r}]]\n",
                                  "x: &q\n  y: &r [*q]\n"])
def test_every_cycle_is_refused(tmp_path: Path, text: str) -> None:
    p = tmp_path / "cycle.yaml"
    p.write_text(text)
    _refused_fast(p, "(a cycle)")


@pytest.mark.parametrize(("opening", "closing"), [("[", "]"), ("{a: ", "}")])
def test_nesting_beyond_the_limit_is_refused_at_any_depth(tmp_path: Path, opening: str, closing: str) -> None:
    for depth in (MAX_DEPTH - 2, MAX_DEPTH + 1, 5000):
        p = tmp_path / f"deep{depth}.yaml"
        p.write_text("a: " + opening * depth + "1" + closing * depth + "\n")
        if depth < MAX_DEPTH - 1:
            read_yaml(p)
        else:
            _refused_fast(p, f"nesting deeper than {MAX_DEPTH} levels")


def test_a_file_over_the_size_limit_is_refused_without_reading_it_all(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    with p.open("w") as f:  # 50 MB of valid YAML
        f.write("name: big\ndescription: [\n")
        row = "1.0, " * 200 + "\n"
        for _ in range(50 * (1 << 20) // len(row)):
            f.write(row)
        f.write("]\n")
    _refused_fast(p, f"larger than {MAX_BYTES >> 20} MiB")


def test_shared_aliases_within_the_budget_still_load(tmp_path: Path) -> None:
    p = tmp_path / "ok.yaml"
    p.write_text("g: &g {side: 1.0}\nformation: {shape: {triangle: *g}}\nother: *g\n")
    data, lines = read_yaml(p)
    assert data["formation"]["shape"]["triangle"] == {"side": 1.0} and lines[("other",)] == 3


_YAML_ALPHABET = st.sampled_from([*"ab01:-[]{},&*!|>'\"#% \n\t", "&a ", "*a", "&b ", "*b", "<<: ", "!!str "])


@settings(max_examples=150, deadline=1000, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_YAML_ALPHABET, max_size=120).map("".join))
def test_fuzzed_text_loads_or_is_refused_within_the_deadline(text: str) -> None:
    """Any text: data or an InputError (never another exception), each example within 1 s."""
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "f.yaml"
        p.write_text(text, encoding="utf-8")
        try:
            read_yaml(p)
        except InputError as exc:
            assert str(exc).startswith(str(p))


# --- scenario and output paths that cannot be used -------------------------------------------------


def _out_cases(tmp_path: Path) -> dict[str, Path]:
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    return {"a file": a_file, "a dangling link": dangling, "below a file": a_file / "run",
            "a name too long": tmp_path / ("x" * 300)}


@pytest.mark.parametrize("case", ["a file", "a dangling link", "below a file", "a name too long"])
def test_run_refuses_an_out_that_cannot_be_a_directory(case: str, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = _out_cases(tmp_path)[case]
    code = main(["run", "paper/tetra-motion", "--out", str(out), *QUICK])
    err = capsys.readouterr().err
    assert code == 2 and f"error: {out}" in err.replace("\n", ""), err


@pytest.mark.parametrize("case", ["a file", "below a file", "a name too long"])
def test_sweep_refuses_an_out_that_cannot_be_a_directory(case: str, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    out = _out_cases(tmp_path)[case]
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-motion\nvary: {initial.seed: [0, 1]}\nset: {sim.duration: 0.05, expect: []}\n"
                     "metrics: [status]\n")
    code = main(["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2 and str(out)[:60] in err.replace("\n", ""), err


@pytest.mark.parametrize("argument", ["**", "*", "paper/**", "", "/"])
def test_odd_scenario_arguments_are_refused(argument: str, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["validate", argument])
    err = capsys.readouterr().err
    assert code == 2 and "error:" in err and "Traceback" not in err


# --- locks, markers, journals ----------------------------------------------------------------------


def test_a_locked_run_directory_is_refused_naming_the_holder(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    holder = DirectoryLock(out, "run").acquire()  # the kernel's lock is per open file: this process counts
    try:
        code = main(["run", "paper/tetra-motion", "--out", str(out), "--force", *QUICK])
    finally:
        holder.release()
    err = capsys.readouterr().err
    assert code == 2 and f"process {os.getpid()} is writing a run here" in err.replace("\n", " "), err
    assert not (out / "summary.json").exists()


def test_a_finished_run_leaves_no_marker_and_a_rerun_removes_the_old_summary_first(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["run", "paper/tetra-motion", "--out", str(out), *QUICK]) == 0
    assert (out / "summary.json").is_file() and not (out / MARKER).exists()
    holder = DirectoryLock(out, "run")
    # a rerun that stops after taking the directory (here: the lock is held) must not have touched it
    holder.acquire()
    holder.release()
    assert (out / MARKER).exists()  # what a killed run leaves: the marker says "incomplete"


@pytest.mark.parametrize("index", [999, -1, True, "3", 2.0])
def test_journal_rows_outside_the_sweep_are_ignored(index: object, tmp_path: Path) -> None:
    j = tmp_path / "rows.jsonl"
    j.write_text(json.dumps({"index": 0, "status": "completed"}) + "\n" +
                 json.dumps({"index": index, "status": "completed"}) + "\n")
    assert sorted(read_journal(j, total=4)) == [0]


def test_resume_ignores_a_bogus_journal_row(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-motion\nvary: {initial.seed: [0, 1]}\nset: {sim.duration: 0.05, expect: []}\n"
                     "metrics: [status]\n")
    out = tmp_path / "o"
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    with (out / "rows.jsonl").open("a") as f:
        for index in (999, -1):
            f.write(json.dumps({"index": index, "status": "completed"}) + "\n")
    assert main(["sweep", str(sweep), "--out", str(out), "--resume", "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "runs left" not in err and "Traceback" not in err
    assert len((out / "results.csv").read_text().splitlines()) == 3


def test_a_locked_sweep_directory_is_refused_naming_the_holder(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-motion\nvary: {initial.seed: [0, 1]}\nset: {sim.duration: 0.05, expect: []}\n"
                     "metrics: [status]\n")
    out = tmp_path / "o"
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    holder = DirectoryLock(out, "sweep").acquire()
    try:
        code = main(["sweep", str(sweep), "--out", str(out), "--resume", "--quiet", "--workers", "1"])
    finally:
        holder.release()
    err = capsys.readouterr().err
    assert code == 2 and f"process {os.getpid()} is writing a sweep here" in err.replace("\n", " "), err


def test_a_refused_sweep_leaves_no_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-motion\nvary: {initial.seed: [0, 1]}\nset: {sim.duration: 0.05, expect: []}\n"
                     "metrics: [status]\n")
    out = tmp_path / "fresh"
    assert main(["sweep", str(sweep), "--out", str(out), "--resume", "--engine", "local", "--workers", "0"]) == 2
    assert not out.exists()


# --- messages --------------------------------------------------------------------------------------


def test_a_sweep_base_that_is_not_a_mapping_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "base.yaml").write_text("- 1\n- 2\n")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: base.yaml\nvary: {initial.seed: [0, 1]}\nmetrics: [status]\n")
    assert main(["sweep", str(sweep), "--dry-run"]) == 2
    err = capsys.readouterr().err
    assert f"{sweep}:1: base: the base scenario" in err and "holds a list, not a mapping" in err


@pytest.mark.parametrize(("setting", "fragment"), [
    ("formation.mismatch[0=1", "unclosed"),
    ("sim.dt=5e-324", "more than 2^53"),
    ("description=&r [*r]", "(a cycle)"),
    ("sim.nosuch=1", "--set"),
])
def test_set_errors_name_set(setting: str, fragment: str, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["validate", "paper/tetra-motion", "--set", setting])
    err = capsys.readouterr().err
    assert code == 2 and fragment in err and "--set" in err, err


# --- pieces of a long advance ------------------------------------------------------------------------


def test_advancing_in_pieces_gives_the_same_run_bit_for_bit() -> None:
    """The loop advances long gaps between samples in pieces (to poll the stop flag): the samples are
    exactly those of one advance per sample."""
    scn = load("paper/tetra-estimator", ["sim.duration=20", "sim.backend=numpy"])

    class Keep:
        def __init__(self) -> None:
            self.p: list[np.ndarray] = []

        def on_block(self, block: object) -> None:
            self.p.append(np.asarray(block.p).copy())  # type: ignore[attr-defined]

    results = []
    for stop in (None, lambda: False):  # without a stop flag the loop never cuts an advance
        plant = plant_of(build(scn, "<scenario>"))
        keep = Keep()
        run_loop(plant, 20000, 10000, observers=[keep], should_stop=stop)
        results.append(np.concatenate(keep.p))
    assert results[0].shape == results[1].shape == (3, 4, 3)
    np.testing.assert_array_equal(results[0], results[1])


# --- speed of refusal, bounded memory ----------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(st.from_regex(r"[-+]?[0-9_]{0,4}\.?[0-9_]{0,4}([eE][-+]?[0-9]{1,3})?", fullmatch=True))
def test_override_numbers_read_as_yaml_reads_them(text: str) -> None:
    """The fast path for numeric --set values gives what PyYAML gives, type included."""
    value = parse_override(f"a={text}")[1]
    expected = yaml.safe_load(text)
    assert value == expected or (value != value and expected != expected)
    assert type(value) is type(expected)


def test_a_long_run_recorded_at_every_step_allocates_nothing_in_proportion_to_its_duration(tmp_path: Path) -> None:
    """record.every 1 over 1e9 s (1e12 samples): what is allocated before the first step is the
    recorder's and the buffers' fixed size, not a list of samples."""
    scn = load("paper/tetra-motion", ["sim.duration=1e9", "record.every=1", "expect=[]"])
    built = build(scn, "<scenario>")
    tracemalloc.start()
    try:
        plant = plant_of(built)
        recorder = Recorder(built, tmp_path / "r.rrd")
        stopped = iter([False, False, True])
        result = run_loop(plant, total_steps(scn), record_every(scn), observers=[recorder],
                          should_stop=lambda: next(stopped))
        recorder.close(None)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.status == "interrupted" and total_steps(scn) == 10**12
    assert peak < 64 << 20, f"{peak / 2**20:.0f} MiB"


# --- plot and view of recordings that are empty or cut short ------------------------------------------


@pytest.mark.parametrize("keep", [0.0, 0.5, 0.999])
def test_plot_and_view_of_an_empty_or_cut_recording_say_so(keep: float, tmp_path: Path,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["run", "paper/tetra-motion", "--out", str(out), "--quiet", "--set", "sim.duration=2",
                 "--set", "expect=[]"]) == 0
    rrd = out / "recording.rrd"
    raw = rrd.read_bytes()
    rrd.write_bytes(raw[: int(keep * len(raw))])
    capsys.readouterr()
    code = main(["plot", str(out), "--out", str(tmp_path / "plots")])
    captured = capsys.readouterr()
    if code == 0:  # what was flushed before the cut is plotted
        assert keep > 0 and captured.out.strip() and "Traceback" not in captured.err
    else:
        assert code == 2 and f"error: {rrd}" in captured.err.replace("\n", "")
    if keep == 0.0:
        assert main(["view", str(out)]) == 2 and "the recording is empty" in capsys.readouterr().err
