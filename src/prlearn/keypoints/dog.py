"""Difference-of-Gaussians keypoints on a mesh scale space (seed 000, section 2.1; Lowe 2004 on images).

D_n = u_{n+1} - u_n approximates (k^2 - 1) t Delta u, the scale-normalised Laplacian, so
responses compare across levels. A vertex i is a keypoint at level n (0 < n < N - 1) when
D_n(i) is a strict extremum over its 1-ring at level n and over itself and its 1-ring at
levels n - 1 and n + 1 (the mesh analogue of the 26-neighbour test), and |D_n(i)| is at
least ``contrast`` x the level's robust maximum (the 99.5th percentile of |D_n|, so that a
few noise spikes do not silence the rest of the level). Its scale is sigma_n = sqrt(2 t_n), a length.
Optionally, edge-like extrema are rejected with ``edge_ratio`` r: the DoG's Hessian in the
tangent plane (a quadric fitted over the 2-ring) must satisfy tr^2 / det < (r + 1)^2 / r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.errors import require
from prlearn.keypoints.keypoint_set import Keypoints
from prlearn.keypoints.neighbourhoods import ring_adjacency, row_max, row_min
from prlearn.keypoints.scale_space import ScaleSpace, ScaleSpaceConfig, build_scale_space
from prlearn.mesh.clean import check_arrays
from prlearn.mesh.curvature import mean_curvature, vertex_normals
from prlearn.mesh.operators import laplacian, mean_edge_length, surface_radius

#: Percentile of |DoG| over a level that stands for its maximum in the contrast test.
ROBUST_MAX_PERCENTILE = 99.5


@dataclass(frozen=True)
class DogConfig:
    """Detection thresholds: ``contrast`` (fraction of the level's robust max |DoG|), ``edge_ratio`` (None: off)."""

    contrast: float = 0.03
    edge_ratio: float | None = None


def dog_extrema(space: ScaleSpace, faces: np.ndarray, config: DogConfig = DogConfig()) -> tuple[np.ndarray, ...]:
    """(vertex indices, levels, responses) of the DoG extrema of ``space``."""
    dog = space.dog()
    ring = ring_adjacency(faces, dog.shape[1])
    ring_max = np.stack([row_max(ring, d) for d in dog])  # each level's 1-ring max and min, computed once
    ring_min = np.stack([row_min(ring, d) for d in dog])
    found = []
    for n in range(1, len(dog) - 1):
        d = dog[n]
        above = np.maximum.reduce([dog[n - 1], dog[n + 1], ring_max[n - 1], ring_max[n + 1]])
        below = np.minimum.reduce([dog[n - 1], dog[n + 1], ring_min[n - 1], ring_min[n + 1]])
        extremum = ((d > ring_max[n]) & (d > above)) | ((d < ring_min[n]) & (d < below))
        strong = np.abs(d) >= config.contrast * np.percentile(np.abs(d), ROBUST_MAX_PERCENTILE)
        idx = np.flatnonzero(extremum & strong)
        found.append((idx, np.full(len(idx), n), d[idx]))
    if not found:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
    return tuple(np.concatenate(parts) for parts in zip(*found))


def _tangent_hessians(vertices, faces, values, indices) -> np.ndarray:
    """[K, 2, 2] Hessians of ``values`` in each vertex's tangent plane, by a quadric fit over its 2-ring."""
    ring = ring_adjacency(faces, len(vertices), rings=2)
    normals = vertex_normals(vertices, faces)
    out = np.zeros((len(indices), 2, 2))
    for row, i in enumerate(indices):
        nb = ring.indices[ring.indptr[i]:ring.indptr[i + 1]]
        n = normals[i]
        e1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        q = vertices[nb] - vertices[i]
        x, y = q @ e1, q @ e2
        design = np.column_stack([x * x / 2, x * y, y * y / 2, x, y, np.ones_like(x)])
        coef = np.linalg.lstsq(design, values[nb] - values[i], rcond=None)[0]
        out[row] = [[coef[0], coef[1]], [coef[1], coef[2]]]
    return out


def space_keypoints(space: ScaleSpace, vertices: np.ndarray, faces: np.ndarray, dog: DogConfig = DogConfig()) -> Keypoints:
    """Keypoints of a built scale space: DoG extrema, the optional edge test, scales as sigma (lengths)."""
    idx, level, response = dog_extrema(space, faces, dog)
    if dog.edge_ratio is not None and len(idx):
        require(dog.edge_ratio > 1, f"dog.edge_ratio: must be > 1, got {dog.edge_ratio}")
        keep = np.zeros(len(idx), dtype=bool)
        for n in np.unique(level):
            at = level == n
            hess = _tangent_hessians(vertices, faces, space.dog()[n], idx[at])
            tr, det = hess[:, 0, 0] + hess[:, 1, 1], np.linalg.det(hess)
            keep[at] = (det > 0) & (tr**2 / np.where(det > 0, det, 1) < (dog.edge_ratio + 1) ** 2 / dog.edge_ratio)
        idx, level, response = idx[keep], level[keep], response[keep]
    return Keypoints(idx, vertices[idx], space.sigmas[level], response, level)


def detect(vertices, faces, operator: str = "mesh", signal=None, scale_space: ScaleSpaceConfig = ScaleSpaceConfig(),
           dog: DogConfig = DogConfig(), **operator_params) -> Keypoints:
    """DoG keypoints of ``signal`` (default: mean curvature) diffused with the LBO ``operator``.

    Plain arrays in (vertices [V, 3], faces [F, 3], a clean mesh: :func:`prlearn.mesh.clean_mesh`);
    ``operator_params`` go to :func:`prlearn.mesh.laplacian`. Returns :class:`Keypoints`
    whose ``scales`` are the levels' sigma = sqrt(2 t) in the mesh's length unit, on the ladder of
    ``scale_space`` (object units by default: up to half the surface radius).
    """
    v, f = check_arrays(vertices, faces)
    u = mean_curvature(v, f) if signal is None else np.asarray(signal, dtype=float)
    stiffness, mass = laplacian(v, f, operator, **operator_params)
    times = scale_space.times(mean_edge_length(v, f), surface_radius(v, f))
    space = build_scale_space(stiffness, mass, u, times, scale_space.solver, scale_space.rtol)
    return space_keypoints(space, v, f, dog)
