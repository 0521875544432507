"""Typed records: dataclasses to JSON or CSV text and back, with their types.

A record written by :func:`to_data` (JSON) or as CSV cells comes back from
:func:`from_data` / :func:`from_text` as the same dataclass with the same
field types: a flag is a ``bool`` or ``None`` again, never the string
``"True"``, so readers compare values, not spellings.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, TypeVar, Union

import numpy as np

R = TypeVar("R")

#: Lines of a pysim CSV file that start with this are comments (the provenance above the column header);
#: :func:`csv_lines` drops them for :class:`csv.DictReader`.
CSV_COMMENT = "#"


def csv_lines(lines):
    """The lines of a CSV file without its :data:`CSV_COMMENT` lines."""
    return (line for line in lines if not line.startswith(CSV_COMMENT))


def to_data(value: Any) -> Any:
    """JSON-ready data: dataclasses become dicts, tuples and arrays lists, numpy scalars Python numbers."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_data(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_data(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _optional(hint: Any) -> tuple[bool, Any]:
    """``(True, X)`` for ``X | None``, else ``(False, hint)``."""
    if typing.get_origin(hint) in (Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(hint)) == 2:
            return True, args[0]
    return False, hint


def _scalar(hint: Any, value: Any, where: str) -> Any:
    if hint is bool:
        if not isinstance(value, bool):
            raise TypeError(f"{where}: {value!r} is not a boolean")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"{where}: {value!r} is not a whole number")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{where}: {value!r} is not a number")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise TypeError(f"{where}: {value!r} is not a string")
        return value
    return value  # Any and untyped fields pass through


def _convert(hint: Any, value: Any, where: str) -> Any:
    optional, hint = _optional(hint)
    if value is None:
        if optional or hint is Any:
            return None
        raise TypeError(f"{where}: missing value")
    if dataclasses.is_dataclass(hint):
        return from_data(hint, value)
    if hint is np.ndarray:  # written by to_data as nested lists of numbers
        if not (isinstance(value, list) and _numbers_only(value)):
            raise TypeError(f"{where}: {value!r} is not an array of numbers")
        try:
            return np.asarray(value, dtype=float)
        except ValueError:  # ragged
            raise TypeError(f"{where}: {value!r} is not an array of numbers (rows of unequal length)") from None
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is list:
        return [_convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value)]
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        return tuple(_convert(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if origin is dict:
        return {k: _convert(args[1], v, f"{where}[{k!r}]") for k, v in value.items()}
    return _scalar(hint, value, where)


def _numbers_only(value: Any) -> bool:
    """Nested lists of ints and floats (no bools, strings or None)."""
    if isinstance(value, list):
        return all(_numbers_only(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def from_data(cls: type[R], data: dict) -> R:
    """The dataclass ``cls`` from :func:`to_data` output (e.g. read from JSON), types checked and restored."""
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - names
    if unknown:
        raise TypeError(f"{cls.__name__}: unknown fields {sorted(unknown)}")
    values = {name: _convert(hints[name], data[name], f"{cls.__name__}.{name}") for name in names if name in data}
    return cls(**values)


def to_text(value: Any) -> str:
    """A CSV cell: ``None`` as the empty cell, floats with full precision."""
    return "" if value is None else (repr(float(value)) if isinstance(value, (float, np.floating)) else str(value))


def from_text(cls: type[R], cells: dict[str, str]) -> R:
    """The flat dataclass ``cls`` from CSV cells written by :func:`to_text`."""
    hints = typing.get_type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        text, where = cells[f.name], f"{cls.__name__}.{f.name}"
        optional, hint = _optional(hints[f.name])
        if text == "" and (optional or hint is not str):
            if not optional:
                raise TypeError(f"{where}: missing value")
            values[f.name] = None
        elif hint is bool:
            if text not in ("True", "False"):
                raise TypeError(f"{where}: {text!r} is not a boolean")
            values[f.name] = text == "True"
        elif hint is int:
            values[f.name] = int(text)
        elif hint is float:
            values[f.name] = float(text)
        else:
            values[f.name] = text
    return cls(**values)
