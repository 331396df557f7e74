"""Turn pydantic validation errors into one-line :class:`InputError` messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from zigrid_cli.errors import InputError
from zigrid_cli.io.yaml_loader import LineMap, format_path

M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], data: Any, lines: LineMap, file: str | Path) -> M:
    """Validate ``data`` as ``model``; on failure raise the first error, located."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        # pydantic puts the union member name or "function-after" into loc; keep data keys only.
        loc = tuple(p for p in err["loc"] if isinstance(p, int) or not str(p).startswith("function-"))
        msg = err["msg"]
        if err["type"] == "missing":
            msg = "required field is missing"
        elif err["type"] == "extra_forbidden":
            msg = "unknown field"
        raise InputError(msg, file=file, line=lines.line_of(loc), field=format_path(loc) or None) from None
