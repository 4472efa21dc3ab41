"""Image points for pose tracking (seed 001, section 2.3): Hough line end points and Shi-Tomasi corners.

scikit-image works in (row, col); everything returned here is (u, v) = (col, row) pixels,
the project's image convention. Lines: Canny edges (``canny_sigma``), then
``probabilistic_hough_line`` with a seeded generator; their end points join the corners
of ``corner_shi_tomasi`` + ``corner_peaks``, refined to sub-pixel positions by
``corner_subpix`` where it converges. Points closer than ``merge_px`` are merged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from skimage.feature import canny, corner_peaks, corner_shi_tomasi, corner_subpix
from skimage.transform import probabilistic_hough_line


@dataclass(frozen=True)
class FeatureConfig:
    """Detector settings, in pixels of the rendered image."""

    canny_sigma: float = 1.5
    hough_threshold: int = 10
    hough_line_length: int = 15
    hough_line_gap: int = 3
    corner_sigma: float = 1.0
    corner_min_distance: int = 4
    corner_threshold_rel: float = 0.02
    subpix_window: int = 7
    merge_px: float = 1.5
    seed: int = 0


def normalise(image: np.ndarray) -> np.ndarray:
    """Float image in [0, 1]: background (median) removed, scaled by the 99.9th percentile."""
    img = np.asarray(image, dtype=float)
    img = img - np.median(img)
    top = np.percentile(img, 99.9)
    return np.clip(img / top, 0.0, 1.0) if top > 0 else np.zeros_like(img)


def image_points(image: np.ndarray, config: FeatureConfig = FeatureConfig()) -> np.ndarray:
    """(u, v) points [P, 2] of an image: Hough segment end points and Shi-Tomasi corners, merged."""
    img = normalise(image)
    if not img.any():
        return np.zeros((0, 2))
    edges = canny(img, sigma=config.canny_sigma)
    segments = probabilistic_hough_line(edges, threshold=config.hough_threshold, line_length=config.hough_line_length,
                                        line_gap=config.hough_line_gap, rng=config.seed)
    ends = np.array([p for seg in segments for p in seg], dtype=float).reshape(-1, 2)  # already (x=col, y=row)
    corners = corner_peaks(corner_shi_tomasi(img, sigma=config.corner_sigma), min_distance=config.corner_min_distance,
                           threshold_rel=config.corner_threshold_rel)
    refined = corner_subpix(img, corners, window_size=config.subpix_window) if len(corners) else corners
    corners = np.where(np.isfinite(refined), refined, corners).astype(float)
    points = np.vstack([ends, corners[:, ::-1]])  # corners come as (row, col)
    if len(points) < 2:
        return points
    pairs = cKDTree(points).query_pairs(config.merge_px, output_type="ndarray")
    drop = np.zeros(len(points), dtype=bool)
    for i, j in pairs:
        if not drop[i]:
            drop[j] = True
    return points[~drop]
