"""Typed values from config mappings: the frozen dataclasses are the schemas of their config groups.

A dataclass's field defaults are the only place a default is written: :func:`defaults_of`
turns them into the plain mapping that ``prlearn.config`` registers as the group's Hydra
node, and :func:`build` turns a composed (possibly overridden) mapping back into the
dataclass, with a one-line error naming an unknown or mistyped key. Needs only the standard
library, so every layer may use it.
"""

from __future__ import annotations

import dataclasses
import functools
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from prlearn.errors import PrlearnError, require


def build(cls, values: dict, where: str):
    """``cls(**values)`` for a dataclass, with a one-line error naming any unknown or mistyped key.

    Each value is checked against its field's annotation first (:func:`conforms`), so
    ``spp=abc`` fails as ``<where>.spp: must be an integer, got 'abc'`` rather than deep in
    the code that uses it. YAML lists become tuples (the library's dataclasses are frozen
    and hold tuples) and integers given for a number become floats (:func:`canonical`), so
    ``noise_floor: 3`` and ``noise_floor: 3.0`` make one config, one checkpoint and one ONNX
    metadata text.
    """
    require(isinstance(values, dict), f"{where}: must be a mapping")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    require(not unknown, f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    hints = field_types(cls)
    for key, value in values.items():
        hint = hints.get(key, Any)
        require(conforms(value, hint), f"{where}.{key}: must be {describe(hint)}, got {value!r}")
    try:
        return cls(**{k: canonical(v, hints.get(k, Any)) for k, v in values.items()})
    except (TypeError, ValueError) as exc:
        raise PrlearnError(f"{where}: {exc}") from None


def canonical(value, hint):
    """A value that :func:`conforms` to ``hint`` in the form the dataclasses hold: lists as tuples, and an
    integer as a float where the annotation takes a float but no integer (``float``, ``float | None``, the
    items of ``tuple[float, ...]``)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if isinstance(value, list | tuple):
        if origin is tuple and args and args[-1] is not Ellipsis and len(args) == len(value):
            return tuple(canonical(v, a) for v, a in zip(value, args))
        item = args[0] if origin in (tuple, list) and args else Any
        return tuple(canonical(v, item) for v in value)
    takes = set(args) if origin in (typing.Union, types.UnionType) else {hint}
    if float in takes and int not in takes and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def check_types(values: dict, hints: dict, where: str = "") -> None:
    """A one-line error for the first of ``values`` (a config's entries) that does not fit its hint in ``hints``."""
    for key, hint in hints.items():
        if key in values:
            require(conforms(values[key], hint), f"{where}{key}: must be {describe(hint)}, got {values[key]!r}")


@functools.cache
def field_types(cls) -> dict:
    """The resolved field annotations of a dataclass (none where they cannot be resolved: then nothing is checked)."""
    try:
        return typing.get_type_hints(cls)
    except (NameError, TypeError):
        return {}


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def conforms(value, hint) -> bool:
    """Whether a config value fits a field annotation: bool, int, float (ints too), str, Path (or str), None,
    unions, Literal, tuple[X, ...] / tuple[X, Y] / list[X] (lists or tuples), Mapping; other classes by isinstance
    (a mapping is accepted for a dataclass, which its own build checks)."""
    if hint is Any:
        return True
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return any(conforms(value, a) for a in args)
    if origin is typing.Literal:
        return value in args
    if origin in (tuple, list):
        if not isinstance(value, (tuple, list)):
            return False
        if origin is tuple and args and args[-1] is not Ellipsis:
            return len(value) == len(args) and all(conforms(v, a) for v, a in zip(value, args))
        return all(conforms(v, args[0]) for v in value) if args else True
    if origin is not None:  # dict[...], Mapping[...], Callable[...]
        return not isinstance(origin, type) or isinstance(value, origin)
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return _is_number(value)
    if hint is Path:
        return isinstance(value, (str, Path))
    if isinstance(hint, type):
        return isinstance(value, hint) or (dataclasses.is_dataclass(hint) and isinstance(value, Mapping))
    return True


def describe(hint) -> str:
    """An annotation in words, for error messages."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (tuple, list):
        if origin is tuple and args and args[-1] is not Ellipsis:
            return f"a list of {len(args)} ({', '.join(describe(a) for a in args)})"
        return f"a list of {describe(args[0]) if args else 'values'}"
    words = {bool: "true or false", int: "an integer", float: "a number", str: "a string", Path: "a path",
             type(None): "null"}
    return words.get(hint, getattr(hint, "__name__", str(hint)))


def plain(value: Any) -> Any:
    """Dataclasses, tuples and paths as YAML-ready dicts, lists and strings (recursively)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "__fspath__"):
        return str(value)
    return value


def defaults_of(instance, drop: tuple[str, ...] = ()) -> dict:
    """The fields of a dataclass instance (usually ``Cls()``) as a config node, without ``drop``."""
    return {k: v for k, v in plain(instance).items() if k not in drop}
