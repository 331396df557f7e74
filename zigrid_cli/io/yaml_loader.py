"""YAML loading that remembers where every value came from.

``load_yaml(path)`` returns the plain data and a :class:`LineMap` from a key path
(``("branches", 3, "x_pu")``) to the 1-based line of that value in the file, so a
validation error can name the file, the line and the field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from zigrid_cli.errors import InputError

KeyPath = tuple[Any, ...]


class LineMap:
    """Line numbers of the values of a YAML document, by key path."""

    def __init__(self, lines: dict[KeyPath, int]) -> None:
        self._lines = lines

    def line_of(self, path: KeyPath) -> int | None:
        """Line of the value at ``path``, or of its nearest parent that is known."""
        path = tuple(path)
        while path:
            if path in self._lines:
                return self._lines[path]
            path = path[:-1]
        return self._lines.get((), None)


_SCALARS = yaml.SafeLoader("")
#: libyaml's parser where PyYAML was built with it (its wheels are): the same nodes,
#: tags and line marks as the pure-Python parser (every YAML file of the repository
#: gives the same data and line map either way), and faster. The scenario, grid and
#: unit files of every run and of every case of a sweep are parsed before anything
#: runs, so the parser's speed is part of a sweep's start (docs/benchmarks.md). A text
#: with a tab goes to the Python parser: libyaml accepts tabs where it refuses them
#: (``a:<tab>1``, a tab before a comment), and a file must not load or fail by
#: which parser PyYAML has.
_PARSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _walk(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int], active: set[int]) -> Any:
    lines[path] = node.start_mark.line + 1
    line = node.start_mark.line + 1
    if id(node) in active:
        raise InputError("recursive YAML alias", line=line, field=format_path(path) or None)
    if isinstance(node, yaml.MappingNode):
        active.add(id(node))
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise InputError("mapping keys must be plain names", line=key_node.start_mark.line + 1, field=format_path(path) or None)
            key = _scalar(key_node, path)
            if key in out:
                raise InputError(
                    f"duplicate key {key!r}",
                    line=key_node.start_mark.line + 1,
                    field=format_path(path + (key,)),
                )
            out[key] = _walk(value_node, path + (key,), lines, active)
            # The line of the key is what an editor shows for the field.
            lines[path + (key,)] = key_node.start_mark.line + 1
        active.discard(id(node))
        return out
    if isinstance(node, yaml.SequenceNode):
        active.add(id(node))
        items = [_walk(item, path + (i,), lines, active) for i, item in enumerate(node.value)]
        active.discard(id(node))
        return items
    return _scalar(node, path)


def _scalar(node: yaml.Node, path: KeyPath) -> Any:
    try:
        value = _SCALARS.construct_object(node, deep=True)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"bad value: {problem}", line=node.start_mark.line + 1, field=format_path(path) or None) from None
    try:
        hash(value)
    except TypeError:
        raise InputError("unsupported value", line=node.start_mark.line + 1, field=format_path(path) or None) from None
    return value


def load_yaml(path: str | Path) -> tuple[Any, LineMap]:
    """Read a YAML file; raise :class:`InputError` naming the file and line on any problem."""
    path = Path(path)
    if not path.exists():
        raise InputError("file not found", file=path)
    if path.is_dir():
        raise InputError("is a directory, expected a YAML file", file=path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", file=path) from None
    if "\t" in text:
        root = _compose_python(text, path)
    else:
        try:
            root = yaml.compose(text, Loader=_PARSER)
        except yaml.YAMLError:
            root = _compose_python(text, path)
    if root is None:
        raise InputError("file is empty", file=path)
    lines: dict[KeyPath, int] = {}
    try:
        data = _walk(root, (), lines, set())
    except InputError as exc:
        raise InputError(exc.message, file=path, line=exc.line, field=exc.field) from None
    return data, LineMap(lines)


def _compose_python(text: str, path: Path) -> yaml.Node | None:
    """The pure-Python parser's nodes, or its error (the messages users have seen;
    libyaml words some differently) naming the line."""
    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(
            f"YAML syntax error: {problem}",
            file=path,
            line=mark.line + 1 if mark is not None else None,
        ) from None


def format_path(path: KeyPath) -> str:
    """``("branches", 3, "x_pu")`` -> ``branches[3].x_pu``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out
