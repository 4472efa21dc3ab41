r"""Keypoint repeatability between a model and a scene keypoint set (seed 000, section 8 metrics).

For each model keypoint i (position p_i, scale s_i) its nearest scene keypoint j is a repeat
when |p_i - q_j| <= l_d, with l_d either ``"half_scale"`` (s_i / 2, per keypoint) or
``"edges"`` (2 x the mesh's mean edge length).

- absolute repeatability: the number of repeated model keypoints;
- relative repeatability: that number over the number of model keypoints;
- scale repeatability: the mean over repeated pairs of the overlap ratio
  |B_i ∩ B_j| / |B_i ∪ B_j| of the balls of radii s_i and s_j centred at p_i and q_j
  (1 for equal scales at the same point; lens volume for intersecting spheres).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from prlearn.errors import require
from prlearn.keypoints.keypoint_set import Keypoints

THRESHOLDS = ("half_scale", "edges")


@dataclass(frozen=True)
class Repeatability:
    """Absolute (count), relative (fraction) and scale (mean overlap ratio) repeatability."""

    absolute: int
    relative: float
    scale: float
    model_count: int
    scene_count: int


def ball_overlap_ratio(distance, r1, r2) -> np.ndarray:
    """Intersection over union of two balls of radii r1, r2 whose centres are ``distance`` apart."""
    d, a, b = (np.asarray(x, dtype=float) for x in np.broadcast_arrays(distance, r1, r2))
    va, vb = 4 / 3 * np.pi * a**3, 4 / 3 * np.pi * b**3
    with np.errstate(divide="ignore", invalid="ignore"):
        lens = np.pi * (a + b - d) ** 2 * (d * d + 2 * d * (a + b) - 3 * (a - b) ** 2) / (12 * d)
    inter = np.where(d >= a + b, 0.0, np.where(d <= np.abs(a - b), np.minimum(va, vb), lens))
    return inter / (va + vb - inter)


def repeatability(model: Keypoints, scene: Keypoints, threshold: str = "half_scale",
                  mean_edge: float | None = None) -> Repeatability:
    """Repeatability of ``scene`` against ``model`` (positions in the same frame and unit)."""
    require(threshold in THRESHOLDS, f"threshold: must be one of {THRESHOLDS}, got {threshold!r}")
    if threshold == "edges":
        require(mean_edge is not None and mean_edge > 0, "mean_edge: needed (a positive length) for threshold='edges'")
    if len(model) == 0 or len(scene) == 0:
        return Repeatability(0, 0.0, 0.0, len(model), len(scene))
    distance, nearest = cKDTree(scene.positions).query(model.positions)
    limit = model.scales / 2 if threshold == "half_scale" else np.full(len(model), 2 * mean_edge)
    repeated = distance <= limit
    count = int(repeated.sum())
    overlap = ball_overlap_ratio(distance[repeated], model.scales[repeated], scene.scales[nearest[repeated]])
    return Repeatability(count, count / len(model), float(overlap.mean()) if count else 0.0, len(model), len(scene))
