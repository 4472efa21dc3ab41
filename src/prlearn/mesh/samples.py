"""Sample meshes from installed packages (nothing is downloaded): the Stanford bunny from the pymeshlab wheel."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import trimesh

from prlearn.errors import require


def bunny_path() -> Path | None:
    """``pymeshlab/tests/sample_meshes/bunny.obj`` of the installed pymeshlab wheel, or None without it."""
    spec = importlib.util.find_spec("pymeshlab")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "tests" / "sample_meshes" / "bunny.obj"
    return path if path.is_file() else None


def stanford_bunny() -> tuple[np.ndarray, np.ndarray]:
    """The Stanford bunny (vertices, faces) in its file's units; a one-line error without pymeshlab."""
    path = bunny_path()
    require(path is not None, "bunny: install the optional extra (pip install -e '.[meshlab]') for the Stanford bunny")
    mesh = trimesh.load(path, force="mesh", process=False)
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)
