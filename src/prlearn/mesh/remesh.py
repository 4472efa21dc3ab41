"""Independent triangulations of a surface, and the Hausdorff distance between two surfaces.

A method that reads a shape from its mesh (keypoints, graphs) must give the same answer on
another triangulation of the same surface, as seed 000's Fig. 6 matches two different meshes
of one model. :func:`isotropic_remesh` makes such a triangulation with MeshLab's isotropic
explicit remeshing (Botsch & Kobbelt 2004, "A remeshing approach to multiresolution
modeling": edge splits, collapses, flips and tangential relaxation towards a target edge
length, with the vertices projected back on the original surface and feature edges sharper
than ``feature_angle_deg`` kept, so a spacecraft's panels and boxes keep their corners).
``resolution`` is the vertex density relative to the input (the target edge is the input's
mean edge / sqrt(resolution)). :func:`hausdorff_distance` checks that the result is the same
surface: the larger of the two one-sided maxima over MeshLab's surface samples.

Needs pymeshlab (the ``meshlab`` extra); without it both raise a one-line error.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from prlearn.errors import PrlearnError, require
from prlearn.mesh.clean import check_arrays, clean_mesh
from prlearn.mesh.operators import mean_edge_length

MISSING = "remeshing needs pymeshlab: pip install -e '.[meshlab]'"


def remeshing_available() -> bool:
    """True when pymeshlab is installed."""
    return importlib.util.find_spec("pymeshlab") is not None


def _meshset(*meshes):
    require(remeshing_available(), MISSING)
    try:
        import pymeshlab
    except (ImportError, OSError) as exc:  # installed, but a system library it needs (libGL) is missing
        raise PrlearnError(f"remeshing: pymeshlab does not load ({exc}); on Debian/Ubuntu: apt-get install libgl1") from None

    ms = pymeshlab.MeshSet()
    for v, f in meshes:
        ms.add_mesh(pymeshlab.Mesh(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int32)))
    return ms, pymeshlab


def isotropic_remesh(vertices, faces, resolution: float = 1.0, feature_angle_deg: float = 30.0,
                     iterations: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Another triangulation of the surface (vertices [V', 3], faces [F', 3], cleaned) at ``resolution`` x the density."""
    require(resolution > 0, f"resolution: must be > 0, got {resolution}")
    v, f = check_arrays(vertices, faces)
    ms, pymeshlab = _meshset((v, f))
    target = mean_edge_length(v, f) / np.sqrt(resolution)
    ms.meshing_isotropic_explicit_remeshing(iterations=iterations, targetlen=pymeshlab.PureValue(target),
                                            featuredeg=feature_angle_deg)
    out = ms.current_mesh()
    v2, f2, _ = clean_mesh(out.vertex_matrix(), out.face_matrix())
    return v2, f2


def hausdorff_distance(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> float:
    """Symmetric Hausdorff distance between surfaces ``a`` and ``b`` (each (vertices, faces)), in their length unit."""
    ms, _ = _meshset(a, b)
    one = ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=True, sampleface=True)
    other = ms.get_hausdorff_distance(sampledmesh=1, targetmesh=0, samplevert=True, sampleface=True)
    return float(max(one["max"], other["max"]))
