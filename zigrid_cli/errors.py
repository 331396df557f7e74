"""The one domain exception family of zigrid, caught in one place by the CLI."""

from __future__ import annotations

from pathlib import Path


class ZigridError(Exception):
    """Base class of every error zigrid reports to the user without a traceback."""

    exit_code = 1


class InputError(ZigridError):
    """Bad input: a file missing or malformed, or a value out of its range.

    Rendered on one line as ``FILE:LINE: FIELD: MESSAGE`` (line and field when known);
    the CLI exits with code 2.
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        self.message = message
        self.file = str(file) if file is not None else None
        self.line = line
        self.field = field
        super().__init__(self.render())

    def render(self) -> str:
        where = ""
        if self.file is not None:
            where = self.file
            if self.line is not None:
                where += f":{self.line}"
            where += ": "
        what = f"{self.field}: " if self.field else ""
        # One line, always: a multi-line message from a library is folded.
        return (where + what + self.message).replace("\n", " ")


class SimulationError(ZigridError):
    """A run that cannot go on (singular network, divergence)."""
