"""prlearn: learning and classical methods for partially resolved space objects.

Layers (lower layers never import higher ones)::

    errors, geometry  ->  catalog  ->  render  ->  (data, models, ...)  ->  scripts

The front door: ``prlearn.Recognizer.load(RUN)`` answers "which object is this, or is it unknown";
``prlearn.Run.open(RUN)`` reads what a run folder holds. See ``docs/architecture.md`` for the layers, frames and
conventions used throughout.
"""

import importlib

from prlearn.errors import PrlearnError

#: Names of the package's front door, loaded on first use (PEP 562): ``import prlearn`` stays light.
_DOOR = {"Recognizer": "prlearn.recognition", "Recognition": "prlearn.recognition", "Track": "prlearn.recognition",
         "Run": "prlearn.runs", "Evaluation": "prlearn.runs"}

__all__ = ["PrlearnError", *_DOOR]
__version__ = "0.1.0"


def __getattr__(name: str):
    if name not in _DOOR:
        raise AttributeError(f"module 'prlearn' has no attribute {name!r}")
    return getattr(importlib.import_module(_DOOR[name]), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_DOOR))
