"""The ``testbed`` command line: thin shells over the Python API, one module per subcommand."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from testbed.signals import quiet_interrupt_while_importing

_imported = quiet_interrupt_while_importing()  # Ctrl-C from here on: exit 130, quietly
from rich.markup import escape

from testbed.cli import compare, listing, plot, run, sweep, validate, view
from testbed.cli.common import err_console, print_input_error
from testbed.errors import (
    EXIT_BROKEN_PIPE,
    EXIT_INTERRUPTED,
    EXIT_INVALID_INPUT,
    EXIT_RUN_FAILED,
    InputError,
    RunError,
)

_imported()


SUBCOMMANDS = (run, validate, listing, view, plot, sweep, compare)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="testbed", description="Formation guidance on ideal and MuJoCo vehicles.")
    sub = parser.add_subparsers(dest="command", required=True)
    for module in SUBCOMMANDS:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except InputError as exc:
        print_input_error(exc)
        return EXIT_INVALID_INPUT
    except RunError as exc:
        err_console.print(f"[bold red]run failed[/]: {escape(str(exc))}", soft_wrap=True)
        return EXIT_RUN_FAILED
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # ``testbed schema | head``: the reader has what it wanted
        _discard_stdout()
        return EXIT_BROKEN_PIPE
    return code


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that flushing it at exit raises nothing more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
