"""Bias correction of a measured COI and the bearing it gives.

The COI lies ``offset(g) x apparent radius`` from the centre of figure, along the sun's
direction projected into the image (:func:`prlearn.coi.centroid_offset`), so the centre
estimate is

    centre_uv = coi_uv - offset(g) * r_px * sun_uv / |sun_uv|,

and the bearing is the unit camera-frame ray through it (pinhole model, OpenCV frame:
x right, y down, z along the boresight).
"""

from __future__ import annotations

import numpy as np

from prlearn.coi.sphere import Law, centroid_offset, check_phase
from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import phase_angle, projected_sun_direction


def _unit_sun(sun_uv: np.ndarray, needed: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(sun_uv, axis=-1, keepdims=True)
    if np.any((norm[..., 0] < 1e-12) & needed):
        require(False, "sun_uv: zero-length sun direction in the image where the offset is not zero "
                       "(sun along the line of sight?)")
    return np.where(norm > 1e-12, sun_uv / np.maximum(norm, 1e-300), 0.0)


def correct(coi_uv, sun_uv, apparent_radius_px, phase_rad, law: Law) -> np.ndarray:
    """Centre-of-figure estimate [..., 2] (pixels) from a measured COI and the sphere bias.

    ``coi_uv`` [..., 2] pixels; ``sun_uv`` [..., 2] the sun's direction in the image (any
    length); ``apparent_radius_px`` the limb radius in pixels (camera.extent_px / 2);
    ``phase_rad`` in [0, pi); ``law`` as for :func:`~prlearn.coi.centroid_offset`.
    """
    coi = np.asarray(coi_uv, dtype=float)
    sun = np.asarray(sun_uv, dtype=float)
    radius = np.asarray(apparent_radius_px, dtype=float)
    require(coi.shape[-1:] == (2,) and sun.shape[-1:] == (2,), "coi_uv/sun_uv: last axis must hold (u, v)")
    require(bool(np.all(np.isfinite(coi))), "coi_uv: must be finite")
    require(bool(np.all(np.isfinite(radius) & (radius >= 0))), "apparent_radius_px: must be finite and >= 0")
    shift = centroid_offset(check_phase(phase_rad), law) * radius
    return coi - shift[..., None] * _unit_sun(sun, shift > 0)


def bearing(camera: PinholeCamera, uv) -> np.ndarray:
    """Unit line-of-sight vectors [..., 3] in the camera frame through image points ``uv`` [..., 2]."""
    uv = np.asarray(uv, dtype=float)
    require(uv.shape[-1:] == (2,) and bool(np.all(np.isfinite(uv))), "uv: need finite (u, v) pairs")
    return camera.pixel_rays(uv[..., 0], uv[..., 1])


def angle_between(a, b) -> np.ndarray:
    """Angle (radians) between unit vectors [..., 3], accurate for tiny angles (atan2 of |a x b| and a . b)."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(np.asarray(a) * np.asarray(b), axis=-1))


def corrected_bearing(camera: PinholeCamera, coi_uv, sun_cam, radius_m, range_m, law: Law,
                      iterations: int = 2) -> np.ndarray:
    """Bias-corrected bearing [..., 3] from a COI, the sun direction (camera frame) and a range estimate.

    The phase angle, the sun's image direction and the apparent radius depend on the line
    of sight itself; they are evaluated at the COI's ray, then re-evaluated at the corrected
    ray (``iterations`` fixed-point passes; each shrinks the error by a factor ~ bias/range).
    ``radius_m`` is the target's (equivalent-sphere) radius.
    """
    sun = np.asarray(sun_cam, dtype=float)
    sun = sun / np.linalg.norm(sun, axis=-1, keepdims=True)
    range_m = np.asarray(range_m, dtype=float)
    radius_px = camera.extent_px(radius_m, range_m) / 2.0
    ray = bearing(camera, coi_uv)
    for _ in range(iterations):
        pos = ray * range_m[..., None]
        centre = correct(coi_uv, projected_sun_direction(pos, sun), radius_px, phase_angle(sun, -ray), law)
        ray = bearing(camera, centre)
    return ray
