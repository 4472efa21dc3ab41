"""Typed values from config mappings: the frozen dataclasses are the schemas of their config groups.

A dataclass's field defaults are the only place a default is written: :func:`defaults_of`
turns them into the plain mapping that ``prlearn.config`` registers as the group's Hydra
node, and :func:`build` turns a composed (possibly overridden) mapping back into the
dataclass, with a one-line error naming an unknown or mistyped key. Needs only the standard
library, so every layer may use it.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from prlearn.errors import PrlearnError, require


def build(cls, values: dict, where: str):
    """``cls(**values)`` for a dataclass, with a one-line error naming any unknown or mistyped key.

    YAML lists become tuples: the library's dataclasses are frozen and hold tuples.
    """
    require(isinstance(values, dict), f"{where}: must be a mapping")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    require(not unknown, f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    try:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
    except TypeError as exc:
        raise PrlearnError(f"{where}: {exc}") from None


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
