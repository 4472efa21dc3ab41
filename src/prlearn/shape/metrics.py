"""Accuracy of a reconstructed shape against the true mesh: volumetric IoU and symmetric Chamfer distance.

- IoU: both closed meshes are voxelised (``trimesh`` surface voxels + hole filling) at the
  same pitch, ``resolution`` voxels across the true mesh's bounding diameter, and compared
  on the cell centres of one common grid over [-R, R]^3 (R the true bounding radius, or
  the reconstruction's if larger): |A ∩ B| / |A ∪ B|.
- Chamfer: ``samples`` points drawn uniformly (by area) on each surface; the mean of the
  nearest-neighbour distances both ways, halved, as a fraction of the true bounding
  diameter.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from prlearn.errors import require


def _filled(mesh: trimesh.Trimesh, pitch: float, points: np.ndarray) -> np.ndarray:
    return mesh.voxelized(pitch=pitch).fill().is_filled(points)


def volumetric_iou(reconstruction: trimesh.Trimesh, truth: trimesh.Trimesh, resolution: int = 128) -> float:
    """Intersection over union of the two solids on a common voxel grid (module docstring)."""
    require(len(reconstruction.faces) > 0, "reconstruction: empty mesh")
    radius = max(np.linalg.norm(truth.vertices, axis=1).max(), np.linalg.norm(reconstruction.vertices, axis=1).max())
    pitch = 2 * np.linalg.norm(truth.vertices, axis=1).max() / resolution
    centres = np.arange(-radius + pitch / 2, radius, pitch)
    grid = np.stack(np.meshgrid(centres, centres, centres, indexing="ij"), axis=-1).reshape(-1, 3)
    a, b = _filled(reconstruction, pitch, grid), _filled(truth, pitch, grid)
    union = np.count_nonzero(a | b)
    return float(np.count_nonzero(a & b) / union) if union else 0.0


def chamfer_fraction(reconstruction: trimesh.Trimesh, truth: trimesh.Trimesh, samples: int = 20000,
                     seed: int = 0) -> float:
    """Symmetric mean surface distance over the true bounding diameter."""
    pa = trimesh.sample.sample_surface(reconstruction, samples, seed=seed)[0]
    pb = trimesh.sample.sample_surface(truth, samples, seed=seed + 1)[0]
    d_ab, d_ba = cKDTree(pb).query(pa)[0], cKDTree(pa).query(pb)[0]
    return float(0.5 * (d_ab.mean() + d_ba.mean()) / (2 * np.linalg.norm(truth.vertices, axis=1).max()))
