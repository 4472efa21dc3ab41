"""View geometry: where the object sits, how it is turned, and where the sun is, per image.

All vectors are in the OpenCV camera frame (metres): ``pos_cam`` is the object origin
(centre of mass), ``sun_cam`` the unit direction from the object toward the sun, and
``r_cam_obj`` rotates object-frame coordinates into the camera frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import phase_angle, sun_direction_at_phase
from prlearn.geometry.rotations import random_rotations


@dataclass(frozen=True)
class ViewBatch:
    """N views: attitudes [N, 3, 3], object positions [N, 3], sun directions [N, 3] and render seeds [N]."""

    r_cam_obj: np.ndarray
    pos_cam: np.ndarray
    sun_cam: np.ndarray
    seeds: np.ndarray

    def __len__(self) -> int:
        return len(self.seeds)

    def __getitem__(self, index) -> "ViewBatch":
        return ViewBatch(self.r_cam_obj[index], self.pos_cam[index], self.sun_cam[index], self.seeds[index])

    @staticmethod
    def concatenate(batches: list["ViewBatch"]) -> "ViewBatch":
        return ViewBatch(*(np.concatenate([getattr(b, f) for b in batches])
                           for f in ("r_cam_obj", "pos_cam", "sun_cam", "seeds")))

    @property
    def phase_rad(self) -> np.ndarray:
        """Phase angle per view: between the sun direction and the direction object -> camera."""
        return phase_angle(self.sun_cam, -self.pos_cam)


@dataclass(frozen=True)
class ViewSampling:
    """How views are drawn: phase range (deg), apparent extent range (px) and the in-frame offset (px)."""

    phase_deg: tuple[float, float]
    extent_px: tuple[float, float]
    max_offset_px: float = 4.0


def sample_view(rng: np.random.Generator, seed: int, sampling: ViewSampling, camera: PinholeCamera,
                radius_m: float) -> ViewBatch:
    """One view: attitude uniform on SO(3), extent and phase uniform in their ranges, random sun azimuth.

    The range puts the object's bounding sphere (``radius_m``) at the drawn extent; the
    object origin is offset from the image centre by up to ``max_offset_px`` per axis, less
    where a large object would leave the frame.
    """
    r = random_rotations(rng, 1)[0]
    extent = rng.uniform(*sampling.extent_px)
    room = max(0.0, min(camera.width, camera.height) / 2.0 - extent / 2.0 - 1.0)
    offset = rng.uniform(-1.0, 1.0, 2) * min(sampling.max_offset_px, room)
    ray = camera.pixel_rays(np.array(camera.cx + offset[0]), np.array(camera.cy + offset[1]))
    pos = ray * camera.range_for_extent(radius_m, extent)
    phase = np.radians(rng.uniform(*sampling.phase_deg))
    sun = sun_direction_at_phase(-pos, phase, rng.uniform(0.0, 2 * np.pi))
    return ViewBatch(r[None], pos[None], sun[None], np.array([seed], dtype=np.uint64))
