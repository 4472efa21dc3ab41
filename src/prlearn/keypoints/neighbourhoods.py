"""Vertex neighbourhoods as sparse matrices, and reductions over them (vectorised, no Python loops)."""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

from prlearn.mesh.operators import unique_edges


def ring_adjacency(faces: np.ndarray, n: int, rings: int = 1) -> sparse.csr_matrix:
    """Boolean CSR [n, n]: j in row i when j is within ``rings`` edges of i (i itself excluded)."""
    e = unique_edges(faces)
    a = sparse.coo_matrix((np.ones(2 * len(e), dtype=bool), (e.ravel(), e[:, ::-1].ravel())), shape=(n, n)).tocsr()
    reach = a.copy()
    for _ in range(rings - 1):
        reach = (reach + reach @ a).astype(bool)
    reach.setdiag(False)
    reach.eliminate_zeros()
    reach.sort_indices()
    return reach


def radius_neighbours(points: np.ndarray, radius: float) -> sparse.csr_matrix:
    """Boolean CSR [n, n]: j in row i when |p_i - p_j| <= radius (i itself included)."""
    tree = cKDTree(points)
    pairs = tree.sparse_distance_matrix(tree, radius, output_type="coo_matrix")
    n = len(points)
    rows = np.concatenate([pairs.row, np.arange(n)])
    cols = np.concatenate([pairs.col, np.arange(n)])
    m = sparse.coo_matrix((np.ones(len(rows), dtype=bool), (rows, cols)), shape=(n, n)).tocsr()
    m.sum_duplicates()
    return m


def row_max(neighbours: sparse.csr_matrix, values: np.ndarray) -> np.ndarray:
    """max_j values[j] over each row's neighbours (-inf for an empty row)."""
    out = np.full(neighbours.shape[0], -np.inf)
    nonempty = np.diff(neighbours.indptr) > 0
    if len(neighbours.indices):
        out[nonempty] = np.maximum.reduceat(values[neighbours.indices], neighbours.indptr[:-1][nonempty])
    return out


def row_min(neighbours: sparse.csr_matrix, values: np.ndarray) -> np.ndarray:
    return -row_max(neighbours, -values)
