"""The project is self-contained: nothing in the repository points outside it.

README, docs, scenario descriptions, code and tests never link or cite the development notes that
live outside the repository; what users need is in docs/ (the paper's slips in docs/paper.md).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# built from pieces so that this file does not match itself
FORBIDDEN = re.compile(r"\.\./" + "shared|/work/" + "shared|" + "NOTES" + r"\.md", re.IGNORECASE)
TEXT_SUFFIXES = {".md", ".py", ".yaml", ".yml", ".toml", ".txt", ".cfg", ".ini", ".xml", ".json", ""}


def tracked_files() -> list[Path]:
    """The files git tracks (or, outside a git checkout, every file but caches and environments)."""
    try:
        out = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout
        return [ROOT / line for line in out.splitlines() if line]
    except (OSError, subprocess.CalledProcessError):
        skip = {".venv", ".git", "runs", "__pycache__", ".mypy_cache", ".ruff_cache", ".pytest_cache"}
        return [p for p in ROOT.rglob("*") if p.is_file() and not skip & set(p.relative_to(ROOT).parts)]


def test_no_reference_outside_the_repository() -> None:
    files = [p for p in tracked_files() if p.is_file() and (p.suffix in TEXT_SUFFIXES or p.name == "Makefile")]
    assert any(p.name == "README.md" for p in files) and any(p.suffix == ".yaml" for p in files)
    hits = []
    for path in files:
        text = path.read_text(encoding="utf-8", errors="replace")
        for lineno, line in enumerate(text.splitlines(), 1):
            if FORBIDDEN.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{lineno}: {line.strip()[:100]}")
    assert not hits, "references outside the repository:\n" + "\n".join(hits)


def test_the_paper_page_exists_and_every_cited_slip_is_in_it() -> None:
    """Every "docs/paper.md, slip N" cited anywhere names a slip that docs/paper.md has."""
    paper = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")
    slips = {int(m) for m in re.findall(r"^## Slip (\d+)", paper, flags=re.MULTILINE)}
    cited: set[int] = set()
    for path in tracked_files():
        if path.suffix in {".md", ".py", ".yaml"} and path.is_file():
            cited |= {int(m) for m in re.findall(r"paper\.md, slip (\d+)", path.read_text(encoding="utf-8"))}
    assert cited, "no scenario or module cites docs/paper.md"
    assert cited <= slips, f"cited slips {sorted(cited - slips)} are not in docs/paper.md"
