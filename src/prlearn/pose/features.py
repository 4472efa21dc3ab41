"""Image points for pose tracking (seed 001, section 2.3): Hough line end points and Shi-Tomasi corners.

scikit-image works in (row, col); everything returned here is (u, v) = (col, row) pixels,
the project's image convention. Lines: Canny edges (``canny_sigma``), then
``probabilistic_hough_line`` with a seeded generator; their end points join the corners
of ``corner_shi_tomasi`` + ``corner_peaks``, refined to sub-pixel positions by
``corner_subpix`` where it converges. Points closer than ``merge_px`` are merged.

A region of interest (``roi``: the pixels around the predicted target, from the tracker) runs
the detector on that crop only; the normalisation's levels still come from the whole frame (a
crop filled by the target has no background to take a median of), so the crop's pixels are
the whole frame's, and points are returned in the whole frame's pixels.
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


def levels(image: np.ndarray) -> tuple[float, float]:
    """The frame's background (median) and its 99.9th percentile above it (the scale of :func:`normalise`)."""
    background, high = np.percentile(np.asarray(image), [50.0, 99.9])  # on the raw pixels: no float copy
    return float(background), float(high - background)


def normalise(image: np.ndarray, frame_levels: tuple[float, float] | None = None) -> np.ndarray:
    """Float image in [0, 1]: the background removed, scaled by the 99.9th percentile above it; both from
    ``frame_levels`` (of the whole frame, when ``image`` is a crop of it) or else from ``image`` itself."""
    background, top = levels(image) if frame_levels is None else frame_levels
    img = np.asarray(image, dtype=float) - background
    return np.clip(img / top, 0.0, 1.0) if top > 0 else np.zeros_like(img)


#: A region of interest: (u0, v0, u1, v1), pixel columns u0..u1-1 and rows v0..v1-1 of the frame.
Roi = tuple[int, int, int, int]


def image_points(image: np.ndarray, config: FeatureConfig = FeatureConfig(), roi: Roi | None = None) -> np.ndarray:
    """(u, v) points [P, 2] of an image (of its ``roi`` only, when given): Hough segment end points and
    Shi-Tomasi corners, merged; in the whole frame's pixels."""
    if roi is None:
        return _points(normalise(image), config)
    u0, v0, u1, v1 = roi
    crop = normalise(image[v0:v1, u0:u1], levels(image))  # the same pixel values as the whole frame's
    return _points(crop, config) + np.array([u0, v0], dtype=float)


def _points(img: np.ndarray, config: FeatureConfig) -> np.ndarray:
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
