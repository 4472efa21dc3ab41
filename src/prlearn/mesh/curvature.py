"""Vertex normals and curvatures of a triangle mesh: the signals the scale space diffuses.

- Normals: area-weighted face normals summed at each vertex (outward for a consistently
  oriented, counter-clockwise mesh).
- Mean curvature: the mean-curvature normal is Delta_S x = -2 H n (Meyer et al. 2003), so
  with the cotangent pair (L, M) of :mod:`prlearn.mesh.operators`,
  H_i = ((M^-1 L x)_i · n_i) / 2, positive where the surface bends away from its normal
  (a sphere of radius R: H = 1/R).
- Gaussian curvature: the angle defect (2 pi - sum of corner angles, pi - sum on the
  boundary) over the mixed vertex area (Meyer et al. 2003, Eq. 9); its sum is 2 pi chi.
Units: 1/length.
"""

from __future__ import annotations

import numpy as np

from prlearn.mesh.clean import check_arrays, edge_face_counts
from prlearn.mesh.operators import cotangent_stiffness, mixed_areas


def vertex_normals(vertices, faces) -> np.ndarray:
    """Unit area-weighted vertex normals [V, 3]."""
    v, f = check_arrays(vertices, faces)
    face_n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # length = 2 x area
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, f[:, k], face_n)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def mean_curvature(vertices, faces) -> np.ndarray:
    """Signed mean curvature H [V] (1/length) from the cotangent Laplacian of the coordinates."""
    v, f = check_arrays(vertices, faces)
    laplace_x = (cotangent_stiffness(v, f) @ v) / mixed_areas(v, f)[:, None]
    return 0.5 * np.einsum("ij,ij->i", laplace_x, vertex_normals(v, f))


def _boundary_vertices(faces: np.ndarray, n: int) -> np.ndarray:
    edges, counts = edge_face_counts(faces)
    boundary = np.zeros(n, dtype=bool)
    boundary[edges[counts == 1].ravel()] = True
    return boundary


def gaussian_curvature(vertices, faces) -> np.ndarray:
    """Gaussian curvature K [V] (1/length^2): angle defect over mixed area."""
    v, f = check_arrays(vertices, faces)
    angle_sum = np.zeros(len(v))
    for k in range(3):
        a = v[f[:, (k + 1) % 3]] - v[f[:, k]]
        b = v[f[:, (k + 2) % 3]] - v[f[:, k]]
        angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
        angle_sum += np.bincount(f[:, k], weights=angle, minlength=len(v))
    defect = np.where(_boundary_vertices(f, len(v)), np.pi, 2 * np.pi) - angle_sum
    return defect / mixed_areas(v, f)
