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


#: how many input errors of one file a user sees at once (PSS/E cases: every record is read
#: and checked, the first ``MAX_REPORTED`` problems are reported together)
MAX_REPORTED = 20


class InputErrors(InputError):
    """Several input errors found in one pass over a file, reported together so that a
    case is fixed in one round. Rendered one error per line (each
    ``FILE:LINE: FIELD: MESSAGE``); ``file``, ``line``, ``field`` and ``message`` are
    the first error's."""

    def __init__(self, errors: list[InputError], truncated: bool = False) -> None:
        flat: list[InputError] = []
        for e in errors:
            flat.extend(e.errors if isinstance(e, InputErrors) else [e])
        self.errors = flat
        self.truncated = truncated
        first = flat[0]
        super().__init__(first.message, file=first.file, line=first.line, field=first.field)

    def render(self) -> str:
        if not hasattr(self, "errors"):  # during InputError.__init__
            return super().render()
        out = [InputError.render(e) for e in self.errors]
        if self.truncated:
            out.append(f"(stopped after {len(self.errors)} errors; fix these and run again)")
        return "\n".join(out)


class Collector:
    """Gathers the InputErrors raised in ``with collector.collect():`` blocks, so a
    reader goes on with the next record; :meth:`check` raises them together (one as
    itself, several as :class:`InputErrors`). At ``limit`` errors it stops at once."""

    def __init__(self, limit: int = MAX_REPORTED) -> None:
        self.errors: list[InputError] = []
        self.limit = limit

    def __len__(self) -> int:
        return len(self.errors)

    def collect(self) -> "_Guard":
        return _Guard(self)

    def add(self, exc: InputError) -> None:
        self.errors.extend(exc.errors if isinstance(exc, InputErrors) else [exc])
        if len(self.errors) >= self.limit:
            raise InputErrors(self.errors[: self.limit], truncated=True) from None

    def check(self) -> None:
        if len(self.errors) == 1:
            raise self.errors[0]
        if self.errors:
            raise InputErrors(self.errors)


class _Guard:
    def __init__(self, owner: Collector) -> None:
        self.owner = owner

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind, exc, tb) -> bool:
        if exc is None or not isinstance(exc, InputError):
            return False
        if isinstance(exc, InputErrors) and exc.truncated:
            return False  # the bound was reached further in: stop
        self.owner.add(exc)
        return True
