"""Turn pydantic validation errors into one-line :class:`InputError` messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from zigrid_cli.errors import InputError
from zigrid_cli.io.yaml_loader import LineMap, format_path

M = TypeVar("M", bound=BaseModel)


def _data_path(data: Any, loc: tuple, keep_last: bool) -> tuple:
    """pydantic's error location with its own steps (a union's tag such as
    ``fault``, ``function-after[...]``) removed: only keys that are in the file,
    plus a missing field's name at the end."""
    out: list = []
    node = data
    for i, p in enumerate(loc):
        if isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            out.append(p)
            node = node[p]
        elif isinstance(node, dict) and p in node:
            out.append(p)
            node = node[p]
        elif keep_last and i == len(loc) - 1:
            out.append(p)
    return tuple(out)


def validate(model: type[M], data: Any, lines: LineMap, file: str | Path) -> M:
    """Validate ``data`` as ``model``; on failure raise the first error, located."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = _data_path(data, err["loc"], keep_last=err["type"] in ("missing", "extra_forbidden"))
        msg = err["msg"]
        if err["type"] == "missing":
            msg = "required field is missing"
        elif err["type"] == "extra_forbidden":
            msg = "unknown field"
        raise InputError(msg, file=file, line=lines.line_of(loc), field=format_path(loc) or None) from None
