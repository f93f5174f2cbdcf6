"""Shared by the viewer tests: whether a headless Rerun viewer can take screenshots here, and a
machine without a display on which no viewer may start."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from testbed.output import viewer


def can_screenshot() -> bool:
    if shutil.which("vulkaninfo") is None and not Path("/usr/share/vulkan/icd.d").is_dir():
        return False
    try:
        return subprocess.run([*viewer.rerun_command(), "--version"], capture_output=True, timeout=60).returncode == 0
    except OSError:
        return False


needs_viewer = pytest.mark.skipif(not can_screenshot(),
                                  reason="needs the rerun program and a Vulkan driver (mesa-vulkan-drivers)")


def without_display(monkeypatch: pytest.MonkeyPatch, spawner: Any) -> None:
    """No DISPLAY or Wayland on Linux; ``spawner.subprocess.Popen`` fails the test if called."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(viewer.sys, "platform", "linux")

    def no_viewer(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("no viewer may start without a display")

    monkeypatch.setattr(spawner.subprocess, "Popen", no_viewer)
