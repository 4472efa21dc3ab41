r"""Discrete Laplace-Beltrami operators on triangle meshes, all in one convention.

Convention. Every operator is a pair (L, M) of scipy sparse matrices: L symmetric positive
semi-definite ("stiffness", L 1 = 0) and M diagonal positive ("mass", vertex areas), so that

    L phi = lambda M phi        approximates    -Delta_S phi = lambda phi

with the continuous spectrum lambda >= 0 (unit sphere: l(l+1)), and the heat equation
du/dt = Delta_S u reads M du/dt = -L u. (libigl's ``cotmatrix`` is -L; robust_laplacian's
is L.) Units: L in length^0 (cotangent) and M in length^2, so lambda is in 1/length^2.

Kinds:

- ``umbrella``: the uniform graph Laplacian L = D - A (D the degrees, A the adjacency),
  with M = diag(d_i l_i^2 / 4), l_i the mean length of vertex i's edges, which makes
  M^-1 L ~ -Delta on a regular 6-valent triangulation (there sum_j (f_j - f_i) =
  (6/4) l^2 Delta f to second order). Ignores the geometry beyond edge lengths.
- ``cotangent``: L_ij = -(cot a_ij + cot b_ij) / 2 over the two angles opposite edge ij
  (Pinkall & Polthier 1993; Meyer et al. 2003), with ``mass="mixed"`` (Voronoi areas,
  obtuse triangles split 1/2 - 1/4 - 1/4; Meyer et al. 2003, Fig. 4) or ``"barycentric"``
  (a third of each incident face).
- ``mesh``: the mesh Laplacian of Belkin, Sun & Wang (2008), "Discrete Laplace operator on
  meshed surfaces", SoCG: (L_h f)(w) = 1/(4 pi h^2) sum_t A(t)/3 sum_{p in t}
  exp(-|p - w|^2 / 4h) (f(p) - f(w)). As a symmetric pair: M = diag(A_i) (barycentric
  areas), L_ij = -A_i A_j G_ij / (4 pi h^2) for i != j, L_ii = -sum_j L_ij, with
  G_ij = exp(-d_ij^2 / 4h). ``h`` is in length^2; default ``h = (h_scale x mean edge)^2``
  with ``h_scale = 1`` (the Gaussian's standard deviation sqrt(2h) is 1.4 edges). Pairs
  are kept where G_ij >= ``cutoff`` (default 1e-4, i.e. d <= sqrt(4 h ln 1/cutoff)),
  found with a KD-tree (``scipy.spatial.cKDTree``).
- ``mesh_geodesic``: the same with d_ij the geodesic distance. The local solver is
  Dijkstra on the edge graph (``scipy.sparse.csgraph.dijkstra``, truncated, in chunks of
  sources), whose path length g_ij bounds the geodesic from above
  (by 5-20 % on triangulations, too much to use as is: it shrinks the spectrum), while the
  chord c_ij bounds it from below. Where g_ij <= ``chord_tolerance`` x c_ij (default 1.3)
  the two points are surface neighbours and the geodesic equals the chord to
  O(curvature^2 d^3), so d_ij = c_ij; elsewhere (across a gap or a fold, where the chord
  would wrongly couple a panel's two sides or two nearby parts) d_ij = g_ij. Pairs never
  reached on the surface within the radius are not coupled at all, which is what
  distinguishes this operator from ``mesh``. The search runs to ``chord_tolerance`` x the
  cut-off radius, so on a smooth surface every pair of ``mesh`` is found and the two
  operators are the same matrix (tested on a sphere).
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from prlearn.errors import require
from prlearn.mesh.clean import check_arrays, edge_face_counts

KINDS = ("umbrella", "cotangent", "mesh", "mesh_geodesic")


def unique_edges(faces: np.ndarray) -> np.ndarray:
    """Undirected edges [E, 2] (i < j) of a triangle mesh."""
    return edge_face_counts(faces)[0]


def mean_edge_length(vertices: np.ndarray, faces: np.ndarray) -> float:
    e = unique_edges(faces)
    return float(np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1).mean())


def surface_centroid(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted centroid of the surface [3]: the same for two triangulations of one surface of any density."""
    area = face_areas(vertices, faces)
    return (vertices[faces].mean(axis=1) * area[:, None]).sum(0) / max(float(area.sum()), 1e-300)


def surface_radius(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Largest distance of a vertex from the surface's area-weighted centroid (a length).

    Two triangulations of one surface give the same centre and, to within an edge's sag, the same radius.
    """
    return float(np.linalg.norm(vertices - surface_centroid(vertices, faces), axis=1).max())


def face_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]],
                                         vertices[faces[:, 2]] - vertices[faces[:, 0]]), axis=1)


def barycentric_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """A third of the area of every incident face, per vertex."""
    return np.bincount(faces.ravel(), weights=np.repeat(face_areas(vertices, faces) / 3, 3), minlength=len(vertices))


def _corner_cotangents(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """cot of the angle at each corner [F, 3] (corner k opposite edge (k+1, k+2)).

    cot = (a . b) / |a x b|, and |a x b| is twice the face area at all three corners.
    """
    p0, p1, p2 = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    e0, e1, e2 = p2 - p1, p0 - p2, p1 - p0  # the edge opposite corner 0, 1, 2
    double_area = np.maximum(np.linalg.norm(np.cross(e1, e2), axis=1), 1e-300)
    dots = np.stack([-np.einsum("ij,ij->i", e2, e1), -np.einsum("ij,ij->i", e0, e2),
                     -np.einsum("ij,ij->i", e1, e0)], axis=1)
    return dots / double_area[:, None]


def _symmetric_stiffness(rows: np.ndarray, cols: np.ndarray, weights: np.ndarray, n: int) -> sparse.csr_matrix:
    """L with L_ij = -w_ij (both orders) and L_ii = sum_j w_ij, from one entry per unordered pair."""
    diagonal = np.bincount(rows, weights=weights, minlength=n) + np.bincount(cols, weights=weights, minlength=n)
    r = np.concatenate([rows, cols, np.arange(n)])
    c = np.concatenate([cols, rows, np.arange(n)])
    return sparse.csr_matrix((np.concatenate([-weights, -weights, diagonal]), (r, c)), shape=(n, n))


def cotangent_stiffness(vertices: np.ndarray, faces: np.ndarray) -> sparse.csr_matrix:
    """The PSD cotangent stiffness: w_ij = (cot a_ij + cot b_ij) / 2 summed over the faces of edge ij."""
    cots = _corner_cotangents(vertices, faces)
    rows = np.concatenate([faces[:, (k + 1) % 3] for k in range(3)])
    cols = np.concatenate([faces[:, (k + 2) % 3] for k in range(3)])
    return _symmetric_stiffness(rows, cols, 0.5 * cots.T.ravel(), len(vertices))


def mixed_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Mixed Voronoi vertex areas of Meyer et al. (2003): Voronoi in non-obtuse faces, 1/2-1/4-1/4 in obtuse ones."""
    cots = _corner_cotangents(vertices, faces)
    area = face_areas(vertices, faces)
    out = np.zeros(len(vertices))
    obtuse_face = np.any(cots < 0, axis=1)
    for k in range(3):
        i, j, m = faces[:, k], faces[:, (k + 1) % 3], faces[:, (k + 2) % 3]
        # Voronoi part of corner k: (|e_ij|^2 cot(angle at m) + |e_im|^2 cot(angle at j)) / 8
        voronoi = (np.sum((vertices[j] - vertices[i]) ** 2, 1) * cots[:, (k + 2) % 3]
                   + np.sum((vertices[m] - vertices[i]) ** 2, 1) * cots[:, (k + 1) % 3]) / 8
        share = np.where(obtuse_face, np.where(cots[:, k] < 0, area / 2, area / 4), voronoi)
        out += np.bincount(i, weights=share, minlength=len(vertices))
    return out


def _umbrella(vertices: np.ndarray, faces: np.ndarray) -> tuple[sparse.csr_matrix, sparse.dia_matrix]:
    e = unique_edges(faces)
    length = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    n = len(vertices)
    degree = np.bincount(e.ravel(), minlength=n).astype(float)
    mean_length = np.bincount(e.ravel(), weights=np.repeat(length, 2), minlength=n) / np.maximum(degree, 1)
    return _symmetric_stiffness(e[:, 0], e[:, 1], np.ones(len(e)), n), sparse.diags(degree * mean_length**2 / 4)


def _gaussian_pairs(vertices, faces, h, cutoff, geodesic, chord_tolerance=1.3, chunk=512):
    radius = np.sqrt(4 * h * np.log(1 / cutoff))
    if not geodesic:
        pairs = cKDTree(vertices).sparse_distance_matrix(cKDTree(vertices), radius, output_type="coo_matrix")
        keep = pairs.row < pairs.col
        return pairs.row[keep], pairs.col[keep], pairs.data[keep]
    e = unique_edges(faces)
    length = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    graph = sparse.coo_matrix((length, (e[:, 0], e[:, 1])), shape=(len(vertices),) * 2).tocsr()
    rows, cols, dist = [], [], []
    for start in range(0, len(vertices), chunk):
        sources = np.arange(start, min(start + chunk, len(vertices)))
        # the search reaches chord_tolerance x radius, so that every pair whose chord is within the radius
        # is found when its path is within the tolerance; pairs are then cut at the radius of the chosen distance
        d = csgraph.dijkstra(graph, directed=False, indices=sources, limit=chord_tolerance * radius)
        r, c = np.nonzero(np.isfinite(d))
        keep = sources[r] < c
        i, j, path = sources[r[keep]], c[keep], d[r[keep], c[keep]]
        chord = np.linalg.norm(vertices[i] - vertices[j], axis=1)
        distance = np.where(path <= chord_tolerance * chord, chord, path)
        near = distance <= radius
        rows.append(i[near])
        cols.append(j[near])
        dist.append(distance[near])
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(dist)


def _mesh_lbo(vertices, faces, h, h_scale, cutoff, geodesic):
    if h is None:
        h = (h_scale * mean_edge_length(vertices, faces)) ** 2
    require(h > 0 and np.isfinite(h), f"h: must be a positive length^2, got {h}")
    require(0 < cutoff < 1, f"cutoff: must be in (0, 1), got {cutoff}")
    area = barycentric_areas(vertices, faces)
    i, j, d = _gaussian_pairs(vertices, faces, h, cutoff, geodesic)
    w = area[i] * area[j] * np.exp(-d**2 / (4 * h)) / (4 * np.pi * h**2)
    return _symmetric_stiffness(i, j, w, len(vertices)), sparse.diags(area)


def laplacian(vertices, faces, kind: str = "cotangent", *, mass: str = "mixed", h: float | None = None,
              h_scale: float = 1.0, cutoff: float = 1e-4) -> tuple[sparse.csr_matrix, sparse.dia_matrix]:
    """(L, M) of the operator ``kind`` (see the module docstring) for plain arrays [V, 3], [F, 3].

    ``mass`` ("mixed" or "barycentric") applies to ``cotangent``; ``h``, ``h_scale`` and
    ``cutoff`` to ``mesh`` and ``mesh_geodesic``. Clean the mesh first
    (:func:`prlearn.mesh.clean_mesh`): zero-area faces and unreferenced vertices are refused
    here rather than turned into NaN or singular masses.
    """
    v, f = check_arrays(vertices, faces)
    require(kind in KINDS, f"kind: unknown operator {kind!r}; known: {list(KINDS)}")
    require(bool(np.all(face_areas(v, f) > 0)), "mesh: zero-area faces; clean it with prlearn.mesh.clean_mesh")
    require(len(np.unique(f)) == len(v), "mesh: unreferenced vertices; clean it with prlearn.mesh.clean_mesh")
    if kind == "umbrella":
        return _umbrella(v, f)
    if kind == "cotangent":
        require(mass in ("mixed", "barycentric"), f"mass: must be 'mixed' or 'barycentric', got {mass!r}")
        areas = mixed_areas(v, f) if mass == "mixed" else barycentric_areas(v, f)
        return cotangent_stiffness(v, f), sparse.diags(areas)
    return _mesh_lbo(v, f, h, h_scale, cutoff, geodesic=kind == "mesh_geodesic")
