"""The ``testbed`` command line: thin shells over the Python API, one module per subcommand."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from rich.markup import escape

from testbed.cli import listing, plot, run, sweep, validate, view
from testbed.cli.common import err_console, print_input_error
from testbed.errors import EXIT_INTERRUPTED, EXIT_INVALID_INPUT, EXIT_RUN_FAILED, InputError, RunError

SUBCOMMANDS = (run, validate, listing, view, plot, sweep)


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
    return code


if __name__ == "__main__":
    sys.exit(main())
