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
from prlearn.geometry.rotations import quat_to_matrix


@dataclass(frozen=True)
class ViewBatch:
    """N views: attitudes [N, 3, 3], object positions [N, 3], sun directions [N, 3] and render seeds [N]."""

    r_cam_obj: np.ndarray
    pos_cam: np.ndarray
    sun_cam: np.ndarray
    seeds: np.ndarray

    def __len__(self) -> int:
        return len(self.seeds)

    def __getitem__(self, index) -> ViewBatch:
        return ViewBatch(self.r_cam_obj[index], self.pos_cam[index], self.sun_cam[index], self.seeds[index])

    @staticmethod
    def concatenate(batches: list[ViewBatch]) -> ViewBatch:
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
    return views_from_draws(draw_view(rng, sampling)[None], np.array([seed], dtype=np.uint64),
                            np.array([sampling.max_offset_px]), camera, np.array([radius_m]))


def sample_views(seeds: list[int], samplings: list[ViewSampling], camera: PinholeCamera,
                 radius_m: float | np.ndarray) -> ViewBatch:
    """One view per seed, view i drawn from ``np.random.default_rng(seeds[i])`` as :func:`sample_view` draws it
    (``radius_m``: one bounding radius, or one per view).

    The same views as ``sample_view`` one by one, bit for bit; the geometry runs on the whole batch.
    """
    draws = np.stack([draw_view(np.random.default_rng(seed), sampling) for seed, sampling in zip(seeds, samplings)])
    return views_from_draws(draws, np.asarray(seeds, dtype=np.uint64), np.array([s.max_offset_px for s in samplings]),
                            camera, np.broadcast_to(np.asarray(radius_m, dtype=float), len(seeds)))


def draw_view(rng: np.random.Generator, sampling: ViewSampling) -> np.ndarray:
    """The random numbers of one view [9], in the order they are drawn from ``rng``: a Gaussian
    quaternion (4), the extent (px), the offset factors in [-1, 1] (2), the phase and the sun azimuth (rad)."""
    q = rng.standard_normal((1, 4))[0]  # random_rotations(rng, 1) draws these
    extent = rng.uniform(*sampling.extent_px)
    offset = rng.uniform(-1.0, 1.0, 2)
    phase = np.radians(rng.uniform(*sampling.phase_deg))
    azimuth = rng.uniform(0.0, 2 * np.pi)
    return np.concatenate([q, [extent], offset, [phase, azimuth]])


def views_from_draws(draws: np.ndarray, seeds: np.ndarray, max_offset_px: np.ndarray, camera: PinholeCamera,
                     radius_m: np.ndarray) -> ViewBatch:
    """Views [N] from their random numbers ``draws`` [N, 9] (:func:`draw_view`; the geometry is :func:`sample_view`'s)."""
    q = draws[:, :4]
    r = quat_to_matrix(q / np.linalg.norm(q, axis=1, keepdims=True))  # as random_rotations does
    extent = draws[:, 4]
    room = np.maximum(0.0, min(camera.width, camera.height) / 2.0 - extent / 2.0 - 1.0)
    offset = draws[:, 5:7] * np.minimum(max_offset_px, room)[:, None]
    ray = camera.pixel_rays(camera.cx + offset[:, 0], camera.cy + offset[:, 1])
    # Per view on Python floats: x ** 2 of a float rounds differently from NumPy's array square in the last
    # bit, and a view's geometry must not depend on the batch it is computed in (byte-identical datasets).
    ranges = [camera.range_for_extent(radius, e) for radius, e in zip(np.asarray(radius_m, dtype=float).tolist(),
                                                                      extent.tolist())]
    pos = ray * np.array(ranges)[:, None]
    sun = sun_direction_at_phase(-pos, draws[:, 7], draws[:, 8])
    return ViewBatch(r, pos, sun, seeds)
