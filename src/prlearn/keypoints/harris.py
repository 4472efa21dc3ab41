r"""Harris3D keypoints: PCL's ``HarrisKeypoint3D`` semantics, and the mesh version of Sipiran & Bustos (2011).

``harris3d`` (PCL semantics, as used by seed 001 with radius 35 mm, threshold 1e-6):

1. Normals by PCA of the points within ``radius`` (PCL's ``NormalEstimation`` with
   ``setRadiusSearch``), or the mesh's area-weighted vertex normals (``normals="mesh"``).
2. For each vertex, C = mean of n n^T over the normals within ``radius``; the HARRIS
   response is det C - 0.04 tr(C)^2 + 0.04 (PCL adds the constant; tr C = 1 for unit
   normals, so the response is det C). Also NOBLE det/tr, LOWE det/tr^2, TOMASI (smallest
   eigenvalue), CURVATURE (PCA surface variation).
3. Non-maximum suppression: a vertex is kept when its response is >= ``threshold`` and no
   vertex within ``radius`` has a larger one. The scale of every keypoint is ``radius``.
4. Refinement (PCL's default ``setRefine(true)``): up to 10 times, the keypoint moves to the
   least-squares intersection of the tangent planes within ``radius``,
   x = (sum n n^T)^-1 sum n n^T p, which puts it on the corner itself; its ``indices`` entry
   is then the nearest vertex, and keypoints that land on the same vertex are merged.

``harris3d_mesh`` (Sipiran & Bustos, "Harris 3D: a robust extension of the Harris operator
for interest point detection on 3D meshes", The Visual Computer 27, 2011): per vertex, its
``rings``-ring is centred, rotated into its PCA frame (normal along z) and fitted with
z = p1/2 x^2 + p2 x y + p3/2 y^2 + p4 x + p5 y + p6; the Gaussian-integrated derivative
products give A = p4^2 + 2 p1^2 + 2 p2^2, B = p5^2 + 2 p2^2 + 2 p3^2,
C = p4 p5 + 2 p1 p2 + 2 p2 p3 and the response h = A B - C^2 - k (A + B)^2 (k = 0.04);
local maxima over the 1-ring are ranked and the top ``fraction`` of the vertex count kept
(or those above ``threshold``). The scale is the ring's mean radius.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.spatial import cKDTree

from prlearn.errors import require
from prlearn.keypoints.keypoint_set import Keypoints
from prlearn.keypoints.neighbourhoods import radius_neighbours, ring_adjacency, row_max
from prlearn.mesh.clean import check_arrays
from prlearn.mesh.curvature import vertex_normals
from prlearn.mesh.operators import mean_edge_length, surface_radius

METHODS = ("harris", "noble", "lowe", "tomasi", "curvature")
#: Default Harris3D radius as a fraction of the surface radius (``prlearn.mesh.surface_radius``): on the DEOS-like
#: mock-up (R = 0.90 m) 3.6 cm, near the seed's 3.5 cm; an absolute ``radius`` overrides it.
RADIUS_FRACTION = 0.04
#: The default radius is at least this many mean edges: PCA normals need a few vertices in each neighbourhood.
MIN_RADIUS_EDGES = 2.0
#: Neighbour pairs a radius may give (about 50 bytes each in the sparse neighbourhood): past this the radius is
#: far too large for the mesh's resolution, and the error says so before memory runs out.
MAX_NEIGHBOUR_PAIRS = 50_000_000

log = logging.getLogger(__name__)


def harris_radius(vertices: np.ndarray, faces: np.ndarray, radius: float | None = None,
                  radius_fraction: float = RADIUS_FRACTION) -> float:
    """The Harris3D radius: ``radius`` (a length) when given, else ``radius_fraction`` x the surface radius
    or ``MIN_RADIUS_EDGES`` mean edges, whichever is larger.

    A radius whose neighbourhoods would exceed ``MAX_NEIGHBOUR_PAIRS`` (estimated from 256
    vertices) is a one-line error naming the radius, the object's size and its mean edge.
    """
    if radius is None:
        require(radius_fraction > 0, f"radius_fraction: must be > 0, got {radius_fraction}")
        radius = max(radius_fraction * surface_radius(vertices, faces),
                     MIN_RADIUS_EDGES * mean_edge_length(vertices, faces))
    require(radius > 0, f"radius: must be a positive length, got {radius}")
    sample = np.random.default_rng(0).choice(len(vertices), min(256, len(vertices)), replace=False)
    per_vertex = np.mean([len(n) for n in cKDTree(vertices).query_ball_point(vertices[sample], radius)])
    require(per_vertex * len(vertices) <= MAX_NEIGHBOUR_PAIRS,
            f"radius: {radius:.4g} gives about {per_vertex:.0f} neighbours per vertex ({len(vertices)} vertices, "
            f"surface radius {surface_radius(vertices, faces):.4g}, mean edge {mean_edge_length(vertices, faces):.3g}):"
            f" too large for this mesh; give a few mean edges, or a radius_fraction (default {RADIUS_FRACTION})")
    return float(radius)


def _neighbourhood_means(neighbours, values: np.ndarray) -> np.ndarray:
    counts = np.asarray(neighbours.sum(axis=1)).ravel()
    return (neighbours.astype(float) @ values) / counts[:, None]


def pca_normals(points: np.ndarray, neighbours) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals [V, 3] (smallest principal axis) and surface variation l0 / (l0 + l1 + l2) per point."""
    mean = _neighbourhood_means(neighbours, points)
    second = _neighbourhood_means(neighbours, np.einsum("ij,ik->ijk", points, points).reshape(len(points), 9))
    cov = second.reshape(-1, 3, 3) - np.einsum("ij,ik->ijk", mean, mean)
    values, vectors = np.linalg.eigh(cov)
    return vectors[:, :, 0], values[:, 0] / np.maximum(values.sum(axis=1), 1e-300)


def harris_response(normals: np.ndarray, neighbours, method: str = "harris", variation=None) -> np.ndarray:
    """Response per vertex from the mean normal outer product over each neighbourhood (PCL formulas)."""
    c = _neighbourhood_means(neighbours, np.einsum("ij,ik->ijk", normals, normals).reshape(len(normals), 9))
    c = c.reshape(-1, 3, 3)
    trace, det = np.trace(c, axis1=1, axis2=2), np.linalg.det(c)
    safe = np.where(trace > 0, trace, 1.0)
    if method == "harris":
        return np.where(trace > 0, 0.04 + det - 0.04 * trace**2, 0.0)
    if method == "noble":
        return np.where(trace > 0, det / safe, 0.0)
    if method == "lowe":
        return np.where(trace > 0, det / safe**2, 0.0)
    if method == "tomasi":
        return np.linalg.eigvalsh(c)[:, 0]
    return variation


def refine_corners(points: np.ndarray, normals: np.ndarray, starts: np.ndarray, radius: float,
                   iterations: int = 10) -> np.ndarray:
    """Move each start [K, 3] to the least-squares intersection of the tangent planes within ``radius``."""
    tree = cKDTree(points)
    out = np.array(starts, dtype=float)
    for k in range(len(out)):
        for _ in range(iterations):
            nb = tree.query_ball_point(out[k], radius)
            nnt = np.einsum("ij,ik->ijk", normals[nb], normals[nb])
            a, b = nnt.sum(0), np.einsum("ijk,ik->j", nnt, points[nb])
            if abs(np.linalg.det(a)) < 1e-12:
                break
            new = np.linalg.solve(a, b)
            moved = np.sum((new - out[k]) ** 2)
            out[k] = new
            if moved <= (1e-3 * radius) ** 2:
                break
    return out


def harris3d(vertices, faces, radius: float | None = None, threshold: float = 1e-6, method: str = "harris",
             normals: str = "pca", nonmax: bool = True, refine: bool = True,
             radius_fraction: float = RADIUS_FRACTION) -> Keypoints:
    """Harris3D keypoints with PCL ``HarrisKeypoint3D`` semantics (module docstring).

    ``radius`` is a length in the mesh's units; without it, ``radius_fraction`` x the
    surface radius (:func:`harris_radius`). No keypoint at all is logged as a warning with
    the radius in mean edges, the usual cause being a radius of about one edge or less.
    """
    v, f = check_arrays(vertices, faces)
    radius = harris_radius(v, f, radius, radius_fraction)
    require(method in METHODS, f"method: must be one of {METHODS}, got {method!r}")
    require(normals in ("pca", "mesh"), f"normals: must be 'pca' or 'mesh', got {normals!r}")
    neighbours = radius_neighbours(v, radius)
    n, variation = pca_normals(v, neighbours)
    if normals == "mesh":
        n = vertex_normals(v, f)
    response = harris_response(n, neighbours, method, variation)
    keep = response >= threshold
    if nonmax:
        keep &= response >= row_max(neighbours, response)
    idx = np.flatnonzero(keep)
    if not len(idx):
        log.warning("harris3d: no keypoint: radius %.4g is %.2g mean edges, the largest response %.3g is below the "
                    "threshold %.3g", radius, radius / mean_edge_length(v, f), float(response.max()), threshold)
    positions = v[idx]
    if refine and len(idx):
        positions = refine_corners(v, n, positions, radius)
        snapped = cKDTree(v).query(positions)[1]
        order = np.argsort(-response[idx])
        _, first = np.unique(snapped[order], return_index=True)
        keep_k = np.sort(order[first])
        idx, positions = snapped[keep_k], positions[keep_k]
        response_k = response[np.flatnonzero(keep)][keep_k]
        return Keypoints(idx, positions, np.full(len(idx), float(radius)), response_k)
    return Keypoints(idx, positions, np.full(len(idx), float(radius)), response[idx])


def _padded_rings(ring, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Neighbour indices [V, W] padded with the vertex itself, and the validity mask [V, W]."""
    counts = np.diff(ring.indptr)
    width = int(counts.max())
    index = np.repeat(np.arange(n)[:, None], width, axis=1)
    valid = np.arange(width)[None, :] < counts[:, None]
    index[valid] = ring.indices
    return index, valid


def sipiran_bustos_response(vertices: np.ndarray, faces: np.ndarray, rings: int = 2, k: float = 0.04):
    """Harris response [V] of Sipiran & Bustos (2011) from a quadric fit in each ``rings``-ring; and the ring radii."""
    n = len(vertices)
    ring = ring_adjacency(faces, n, rings)
    index, valid = _padded_rings(ring, n)
    w = valid.astype(float)
    q = vertices[index] - (w[..., None] * vertices[index]).sum(1, keepdims=True) / w.sum(1)[:, None, None]
    cov = np.einsum("vw,vwi,vwj->vij", w, q, q)
    frame = np.linalg.eigh(cov)[1][:, :, ::-1]  # columns: largest, middle, smallest (normal)
    local = np.einsum("vwi,vij->vwj", vertices[index] - vertices[:, None, :], frame)
    x, y, z = local[..., 0], local[..., 1], local[..., 2]
    design = np.stack([x * x / 2, x * y, y * y / 2, x, y, np.ones_like(x)], axis=-1) * w[..., None]
    normal_eq = np.einsum("vwi,vwj->vij", design, design) + 1e-12 * np.eye(6)
    p = np.linalg.solve(normal_eq, np.einsum("vwi,vw->vi", design, z * w)[..., None])[..., 0]
    a = p[:, 3] ** 2 + 2 * p[:, 0] ** 2 + 2 * p[:, 1] ** 2
    b = p[:, 4] ** 2 + 2 * p[:, 1] ** 2 + 2 * p[:, 2] ** 2
    c = p[:, 3] * p[:, 4] + 2 * p[:, 0] * p[:, 1] + 2 * p[:, 1] * p[:, 2]
    radii = (np.linalg.norm(local, axis=-1) * w).sum(1) / w.sum(1)
    return a * b - c * c - k * (a + b) ** 2, radii


def harris3d_mesh(vertices, faces, rings: int = 2, fraction: float = 0.01, threshold: float | None = None,
                  k: float = 0.04) -> Keypoints:
    """Sipiran-Bustos Harris3D: 1-ring maxima of the quadric-fit response, top ``fraction`` (or above ``threshold``)."""
    v, f = check_arrays(vertices, faces)
    require(rings >= 1, f"rings: must be >= 1, got {rings}")
    require(0 < fraction <= 1, f"fraction: must be in (0, 1], got {fraction}")
    response, radii = sipiran_bustos_response(v, f, rings, k)
    maxima = np.flatnonzero(response > row_max(ring_adjacency(f, len(v)), response))
    if threshold is not None:
        idx = maxima[response[maxima] >= threshold]
    else:
        idx = maxima[np.argsort(-response[maxima])[: max(1, int(round(fraction * len(v))))]]
    return Keypoints(idx, v[idx], radii[idx], response[idx])
