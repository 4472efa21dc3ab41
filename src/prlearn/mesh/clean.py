"""Mesh validation and cleaning: plain (vertices, faces) arrays in, a clean triangle mesh and a report out.

Real meshes carry duplicate vertices (STL), unreferenced vertices, degenerate or zero-area
faces, repeated faces, non-manifold edges and several components. The operators need none
of the first four (they would give NaN cotangents or zero masses), so :func:`clean_mesh`
removes them and says what it did; non-manifold edges and components are kept (every
operator here is defined on them) and counted. A mesh that cannot be repaired (wrong
shapes, NaN coordinates, indices out of range, nothing left) is a one-line error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from prlearn.errors import require


@dataclass(frozen=True)
class CleanReport:
    """What :func:`clean_mesh` changed and found."""

    merged_vertices: int
    unreferenced_vertices: int
    degenerate_faces: int
    duplicate_faces: int
    non_manifold_edges: int
    boundary_edges: int
    components: int

    @property
    def changed(self) -> bool:
        return bool(self.merged_vertices or self.unreferenced_vertices or self.degenerate_faces
                    or self.duplicate_faces)

    def summary(self) -> str:
        return (f"merged {self.merged_vertices} duplicate and dropped {self.unreferenced_vertices} unreferenced "
                f"vertices, dropped {self.degenerate_faces} degenerate and {self.duplicate_faces} duplicate faces; "
                f"{self.non_manifold_edges} non-manifold and {self.boundary_edges} boundary edges, "
                f"{self.components} component(s)")


def check_arrays(vertices, faces, name: str = "mesh") -> tuple[np.ndarray, np.ndarray]:
    """Vertices [V, 3] float64 and faces [F, 3] int64, or a one-line error naming what is wrong."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces)
    require(v.ndim == 2 and v.shape[1] == 3, f"{name}: vertices must be [V, 3], got shape {v.shape}")
    require(f.ndim == 2 and f.shape[1] == 3, f"{name}: faces must be [F, 3] triangles, got shape {f.shape}")
    require(len(f) > 0, f"{name}: no faces")
    require(np.issubdtype(f.dtype, np.integer), f"{name}: face indices must be integers, got {f.dtype}")
    require(bool(np.all(np.isfinite(v))), f"{name}: {int(np.sum(~np.isfinite(v).all(1)))} vertices with NaN/inf")
    require(f.min() >= 0 and f.max() < len(v), f"{name}: face indices must be in [0, {len(v) - 1}], "
                                               f"got [{f.min()}, {f.max()}]")
    return v, f.astype(np.int64)


def edge_face_counts(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges [E, 2] (sorted pairs) and how many faces use each."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    base = np.int64(e.max()) + 1 if len(e) else np.int64(1)
    keys, counts = np.unique(e[:, 0] * base + e[:, 1], return_counts=True)  # 1D keys: much faster than axis=0
    return np.stack([keys // base, keys % base], axis=1), counts


def clean_mesh(vertices, faces, merge_tolerance: float = 1e-9) -> tuple[np.ndarray, np.ndarray, CleanReport]:
    """Clean a triangle mesh; ``merge_tolerance`` is relative to the bounding-box diagonal."""
    v, f = check_arrays(vertices, faces)
    scale = float(np.linalg.norm(v.max(0) - v.min(0))) or 1.0
    keys = np.round(v / (merge_tolerance * scale)).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    merged = len(v) - len(first)
    v, f = v[first], inverse.reshape(-1)[f]
    cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])
    degenerate = repeated | (area <= 1e-14 * scale**2)
    f = f[~degenerate]
    require(len(f) > 0, "mesh: every face is degenerate (zero area)")
    _, unique_faces = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    duplicates = len(f) - len(unique_faces)
    f = f[np.sort(unique_faces)]
    used = np.unique(f)
    unreferenced = len(v) - len(used)
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    v, f = v[used], remap[f]
    edges, counts = edge_face_counts(f)
    graph = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(v), len(v)))
    components = csgraph.connected_components(graph, directed=False)[0]
    return v, f, CleanReport(merged, unreferenced, int(degenerate.sum()), duplicates, int(np.sum(counts > 2)),
                             int(np.sum(counts == 1)), int(components))
