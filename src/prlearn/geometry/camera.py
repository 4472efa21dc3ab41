"""Pinhole camera in the OpenCV convention.

Camera frame: x right, y down, z along the boresight (metres). Image coordinates
(u, v) = (column, row) in pixels, the centre of the top-left pixel at (0, 0), so the
image centre is at ((W - 1) / 2, (H - 1) / 2). Square pixels, no distortion.

    u = fx * x / z + cx,   v = fy * y / z + cy,   fx = fy = f / pitch,
    cx = W / 2 - 0.5,       cy = H / 2 - 0.5.

Mitsuba's ``perspective`` sensor with ``fov_axis='x'`` and
``fov = 2 atan((W / 2) / fx)`` is the same model (tested in ``tests/render``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from prlearn.errors import require

#: The largest frame side: a render batch holds its frames in memory (8192^2 float64 is 0.5 GiB a frame).
MAX_SIDE_PX = 8192


@dataclass(frozen=True)
class PinholeCamera:
    """Pinhole optics: focal length and pixel pitch in metres, resolution in pixels."""

    width: int = 64
    height: int = 64
    focal_length_m: float = 0.1
    pixel_pitch_m: float = 10e-6

    def __post_init__(self) -> None:
        require(1 <= self.width <= MAX_SIDE_PX and 1 <= self.height <= MAX_SIDE_PX,
                f"camera.width/height: must be in 1..{MAX_SIDE_PX} px, got {self.width} x {self.height}")
        require(math.isfinite(self.focal_length_m) and self.focal_length_m > 0,
                f"camera.focal_length_m: must be a finite length > 0, got {self.focal_length_m}")
        require(math.isfinite(self.pixel_pitch_m) and self.pixel_pitch_m > 0,
                f"camera.pixel_pitch_m: must be a finite length > 0, got {self.pixel_pitch_m}")

    @property
    def fx(self) -> float:
        """Focal length in pixels (fx = fy)."""
        return self.focal_length_m / self.pixel_pitch_m

    @property
    def cx(self) -> float:
        return self.width / 2 - 0.5

    @property
    def cy(self) -> float:
        return self.height / 2 - 0.5

    @property
    def fov_x_rad(self) -> float:
        """Full horizontal field of view, radians."""
        return 2.0 * math.atan((self.width / 2) / self.fx)

    @property
    def intrinsics(self) -> np.ndarray:
        """The 3x3 matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fx, self.cy], [0.0, 0.0, 1.0]])

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """Project camera-frame points [..., 3] (metres, z > 0) to pixels [..., 2] (u, v)."""
        p = np.asarray(points_cam, dtype=float)
        return np.stack(
            [self.fx * p[..., 0] / p[..., 2] + self.cx, self.fx * p[..., 1] / p[..., 2] + self.cy],
            axis=-1,
        )

    def pixel_rays(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Unit ray directions [..., 3] in the camera frame through image points (u, v)."""
        d = np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fx, np.ones_like(u)], axis=-1)
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def extent_px(self, radius_m: np.ndarray, range_m: np.ndarray) -> np.ndarray:
        """Apparent diameter in pixels of a sphere of ``radius_m`` at ``range_m`` on the boresight.

        The sphere subtends a half-angle asin(R/d); its limb images at a radius
        fx * tan(asin(R/d)) = fx * R / sqrt(d^2 - R^2).
        """
        r = np.asarray(radius_m, dtype=float)
        d = np.asarray(range_m, dtype=float)
        return 2.0 * self.fx * r / np.sqrt(d**2 - r**2)

    def range_for_extent(self, radius_m: np.ndarray, extent_px: np.ndarray) -> np.ndarray:
        """Range (metres) at which a sphere of ``radius_m`` spans ``extent_px`` pixels (inverse of extent_px)."""
        r = np.asarray(radius_m, dtype=float)
        e = np.asarray(extent_px, dtype=float)
        return r * np.sqrt(1.0 + (2.0 * self.fx / e) ** 2)
