"""Phase-angle geometry and the seed study's phase-angle bins.

The phase angle g is the angle at the object between the direction to the sun and the
direction to the camera. Sun direction vectors are unit vectors pointing from the
object toward the sun (the sun is far enough that it is the same for every point).

Bins: Christian et al. (2019), final report, Table 1 (from Ertl & Christian, AAS 18-412):
five overlapping training ranges and the disjoint operational ranges that route an image
to one network at run time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.errors import PrlearnError, require


@dataclass(frozen=True)
class PhaseBin:
    """One phase-angle bin, angles in degrees: training images sample ``train``, test images ``operational``."""

    index: int
    train_deg: tuple[float, float]
    operational_deg: tuple[float, float]

    def __post_init__(self) -> None:
        for name, (lo, hi) in (("train_deg", self.train_deg), ("operational_deg", self.operational_deg)):
            require(0.0 <= lo < hi < 180.0,
                    f"bins[{self.index}].{name} must satisfy 0 <= min < max < 180 deg, got [{lo}, {hi}]")

    def range_for_split(self, split: str) -> tuple[float, float]:
        """Phase range in degrees sampled for a dataset split (train/val: training range; test: operational)."""
        return self.operational_deg if split == "test" else self.train_deg


SEED_BINS: tuple[PhaseBin, ...] = (
    PhaseBin(0, (0.0, 34.0), (0.0, 30.0)),
    PhaseBin(1, (26.0, 60.0), (30.0, 56.0)),
    PhaseBin(2, (52.0, 86.0), (56.0, 82.0)),
    PhaseBin(3, (78.0, 112.0), (82.0, 108.0)),
    PhaseBin(4, (104.0, 138.0), (108.0, 134.0)),
)


def bin_for_phase(phase_deg: np.ndarray, bins: tuple[PhaseBin, ...] = SEED_BINS) -> np.ndarray:
    """Index of the bin whose operational range contains each phase angle (degrees); -1 outside all.

    Ranges are half-open [lo, hi) except that the last bin includes its upper end.
    """
    g = np.asarray(phase_deg, dtype=float)
    out = np.full(g.shape, -1, dtype=int)
    for i, b in enumerate(bins):
        lo, hi = b.operational_deg
        inside = (g >= lo) & ((g < hi) | ((i == len(bins) - 1) & (g <= hi)))
        out = np.where((out < 0) & inside, b.index, out)
    return out


def phase_angle(sun_dir: np.ndarray, object_to_camera: np.ndarray) -> np.ndarray:
    """Phase angle (radians) between the unit direction to the sun and the direction to the camera [..., 3]."""
    s = np.asarray(sun_dir, dtype=float)
    c = np.asarray(object_to_camera, dtype=float)
    s = s / np.linalg.norm(s, axis=-1, keepdims=True)
    c = c / np.linalg.norm(c, axis=-1, keepdims=True)
    # atan2 of |s x c| and s . c is accurate near 0 and 180 deg, unlike acos.
    return np.arctan2(np.linalg.norm(np.cross(s, c), axis=-1), np.sum(s * c, axis=-1))


def sun_direction_at_phase(
    object_to_camera: np.ndarray, phase_rad: np.ndarray, azimuth_rad: np.ndarray
) -> np.ndarray:
    """Unit sun directions [..., 3] at phase angle ``phase_rad`` from ``object_to_camera``.

    ``azimuth_rad`` turns the sun about the object-camera line; in the camera frame with
    ``object_to_camera`` close to -z, azimuth 0 puts the sun toward +x (image right).
    """
    c = np.asarray(object_to_camera, dtype=float)
    c = c / np.linalg.norm(c, axis=-1, keepdims=True)
    helper = np.where(np.abs(c[..., 1:2]) < 0.9, np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    e2 = np.cross(c, helper)
    e2 /= np.linalg.norm(e2, axis=-1, keepdims=True)
    e1 = np.cross(e2, c)
    g = np.asarray(phase_rad, dtype=float)[..., None]
    a = np.asarray(azimuth_rad, dtype=float)[..., None]
    return np.cos(g) * c + np.sin(g) * (np.cos(a) * e1 + np.sin(a) * e2)


def projected_sun_direction(pos_cam: np.ndarray, sun_cam: np.ndarray) -> np.ndarray:
    """Unit image direction [..., 2] (u, v) in which the sun lies from the projected point ``pos_cam``.

    Both arguments are camera-frame vectors [..., 3]. The derivative of the pinhole
    projection at ``pos_cam`` along ``sun_cam`` is
    d(u, v) ∝ (s_x z - x s_z, s_y z - y s_z); zero-length at phase 0 or 180 deg gives (0, 0).
    """
    p = np.asarray(pos_cam, dtype=float)
    s = np.asarray(sun_cam, dtype=float)
    du = s[..., 0] * p[..., 2] - p[..., 0] * s[..., 2]
    dv = s[..., 1] * p[..., 2] - p[..., 1] * s[..., 2]
    d = np.stack([du, dv], axis=-1)
    n = np.linalg.norm(d, axis=-1, keepdims=True)
    return np.where(n > 1e-12 * np.linalg.norm(p, axis=-1, keepdims=True), d / np.maximum(n, 1e-300), 0.0)


def pair_from_config(values, where: str) -> tuple[float, float]:
    """A config's [min, max] as two floats; a one-line error names ``where``."""
    require(isinstance(values, (list, tuple)) and len(values) == 2, f"{where}: must be [min, max]")
    try:
        return float(values[0]), float(values[1])
    except (TypeError, ValueError):
        raise PrlearnError(f"{where}: must be two numbers, got {values}") from None


def bins_from_config(raw: list) -> tuple[PhaseBin, ...]:
    """Phase bins from a list of {train_deg: [lo, hi], operational_deg: [lo, hi]} (index = position)."""
    require(isinstance(raw, list) and raw, "bins: must be a non-empty list")
    return tuple(PhaseBin(i, pair_from_config(b.get("train_deg"), f"bins[{i}].train_deg"),
                          pair_from_config(b.get("operational_deg"), f"bins[{i}].operational_deg"))
                 for i, b in enumerate(raw))
