"""Errors a user sees, with the exit codes of the command line."""

from __future__ import annotations

EXIT_OK = 0
EXIT_EXPECTATION_FAILED = 1
EXIT_INVALID_INPUT = 2
EXIT_RUN_FAILED = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout went away (``testbed schema | head``)


class InputError(Exception):
    """Invalid user input: names the file, the field path (dotted) and, where known, the line."""

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None, line: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.field = field
        self.line = line

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        if self.field:
            return f"{where}: {self.field}: {self.message}"
        return f"{where}: {self.message}"


def collected(errors: list[InputError]) -> InputError:
    """One error as itself, several as InputErrors (raise the result)."""
    return errors[0] if len(errors) == 1 else InputErrors(errors)


class InputErrors(InputError):
    """Several problems in one file, reported together."""

    def __init__(self, errors: list[InputError]):
        super().__init__("; ".join(e.message for e in errors), file=errors[0].file if errors else None)
        self.errors = errors

    def __str__(self) -> str:
        return "\n".join(str(e) for e in self.errors)


class RunError(Exception):
    """A run (or sweep) that could not go on for a reason outside its input, such as a full disk
    (exit 3); the message says what failed and where."""
