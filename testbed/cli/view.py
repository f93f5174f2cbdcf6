"""``testbed view PATH``: open a run's recording in the Rerun viewer, or screenshot it headless."""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

from testbed.errors import EXIT_OK, EXIT_RUN_FAILED, InputError
from testbed.output.viewer import (
    DEFAULT_WINDOW,
    has_display,
    rerun_command,
    resolve_recording,
    screenshot_command,
    take_screenshot,
)


def cmd_view(args: argparse.Namespace) -> int:
    rrd = resolve_recording(args.path)
    if rrd.is_file() and rrd.stat().st_size == 0:
        raise InputError("the recording is empty (the run was stopped before it wrote anything)", file=str(rrd))
    if args.screenshot:
        png = Path(args.screenshot)
        print(f"rendering {rrd} headless to {png} ...", file=sys.stderr)
        try:
            shot = take_screenshot(rrd, png, args.window_size)
        except (RuntimeError, subprocess.TimeoutExpired, OSError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_RUN_FAILED
        print(f"the whole recording loaded in {shot.load_s:.1f} s; time cursor at its last sample, "
              f"t = {shot.cursor_s:.3f} s", file=sys.stderr)
        print(png)
        return EXIT_OK
    if not has_display():
        print("No display (neither DISPLAY nor WAYLAND_DISPLAY is set), so the viewer cannot open a window.")
        print("Render the recording to a PNG instead (it waits until the whole file is loaded):")
        print(f"  testbed view {shlex.quote(args.path)} --screenshot shot.png")
        print("or, without waiting for a large file to load (the picture may show part of the run):")
        print(f"  {screenshot_command(rrd, 'shot.png', args.window_size)}")
        print("(the headless viewer needs Vulkan: apt-get install libvulkan1 mesa-vulkan-drivers)")
        return EXIT_OK
    cmd = [*rerun_command(), str(rrd)]
    print(f"opening {rrd} in the Rerun viewer ({shlex.join(cmd)}); close its window to return", file=sys.stderr)
    proc = subprocess.Popen(cmd)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        proc.wait(timeout=10)
        return EXIT_OK


def register(sub: Any) -> None:
    view = sub.add_parser("view", help="open a run directory or .rrd in the Rerun viewer (or screenshot it)")
    view.add_argument("path", help="a run directory (with recording.rrd) or an .rrd file")
    view.add_argument("--screenshot", metavar="PNG", help="render headless to this PNG instead of opening a window")
    view.add_argument("--window-size", default=DEFAULT_WINDOW, metavar="WxH",
                      help=f"viewer size in points for --screenshot (default {DEFAULT_WINDOW}; the PNG is 2x)")
    view.set_defaults(func=cmd_view)
