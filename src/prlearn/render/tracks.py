"""Rendered tracks: one object seen frame after frame as a rendezvous camera sees it, with ground truth.

A track is ``frames`` images of one object at ``frame_interval_s`` spacing. Over the track the
object spins at a constant rate about a fixed axis (torque-free rotation about a principal
axis), the range closes at a constant rate (approach) or stays put (station keeping), and the
phase angle drifts slowly; the object's place in the image and the sun's azimuth about the
line of sight stay fixed. All vectors are in the OpenCV camera frame, taken as inertial over
the track (a target-pointing camera on a slowly moving chaser).

Frame f at time t_f = f dt (f = 0 .. frames - 1):

    R_f = Rot(axis, omega t_f) R_0                         attitude (object -> camera)
    d_f = d_0 + (d_1 - d_0) t_f / t_last                   range: d_0 at extent e_0, d_1 at e_0 g
    phase_f = phase_0 + phase_rate t_f                     inside the bin's range for the whole track

with R_0 uniform on SO(3), the axis uniform on the sphere, omega uniform in
``spin_rate_deg_s``, the extent growth g uniform in ``extent_growth`` (1 = station keeping),
e_0 uniform so that both ends lie in the dataset's extent range, and the phase rate uniform
in +-``phase_rate_deg_s``. Consecutive frames are correlated, as in flight: that is the point
of a track (``prlearn.learn.fusion`` fuses them).

Seeds: a track's geometry comes from ``default_rng(track seed)``; frame f renders and gets its
sensor noise from SeedSequence([track seed, f]), so any frame can be regenerated alone from
its manifest row (``track_seed``, ``frame``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import sun_direction_at_phase
from prlearn.geometry.rotations import quat_to_matrix, rotation_about_axis
from prlearn.render.views import ViewBatch

#: Manifest columns a track dataset adds to the view columns: which track and frame, and the spin truth.
TRACK_COLUMNS = ["track", "frame", "time_s", "track_seed", "spin_rate_deg_s", "spin_axis_x", "spin_axis_y",
                 "spin_axis_z"]


@dataclass(frozen=True)
class TrackSampling:
    """How tracks are drawn: frames per track, their spacing (s), spin rate (deg/s), extent growth over the
    track (last / first, 1 = station keeping) and the largest phase drift rate (deg/s)."""

    frames: int = 20
    frame_interval_s: float = 1.0
    spin_rate_deg_s: tuple[float, float] = (0.5, 5.0)
    extent_growth: tuple[float, float] = (1.0, 1.5)
    phase_rate_deg_s: float = 0.1

    def __post_init__(self) -> None:
        require(self.frames >= 1, f"tracks.frames: must be >= 1, got {self.frames}")
        require(self.frame_interval_s > 0, f"tracks.frame_interval_s: must be > 0, got {self.frame_interval_s}")
        lo, hi = self.spin_rate_deg_s
        require(0 <= lo <= hi, f"tracks.spin_rate_deg_s: need 0 <= min <= max, got [{lo}, {hi}]")
        lo, hi = self.extent_growth
        require(0 < lo <= hi, f"tracks.extent_growth: need 0 < min <= max, got [{lo}, {hi}]")
        require(self.phase_rate_deg_s >= 0, f"tracks.phase_rate_deg_s: must be >= 0, got {self.phase_rate_deg_s}")

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame."""
        return (self.frames - 1) * self.frame_interval_s

    def check_fits(self, phase_deg: tuple[float, float], extent_px: tuple[float, float], where: str) -> None:
        """A one-line error when a track cannot stay inside a phase range (deg) or the extent range (px)."""
        drift = self.phase_rate_deg_s * self.duration_s
        require(phase_deg[1] - phase_deg[0] >= drift,
                f"tracks.phase_rate_deg_s: a drift of up to {drift:g} deg over a track does not fit the "
                f"{phase_deg[0]:g}-{phase_deg[1]:g} deg range of {where}")
        require(extent_px[1] >= extent_px[0] * self.extent_growth[1],
                f"tracks.extent_growth: a growth of {self.extent_growth[1]:g} x does not fit dataset.extent_px "
                f"{list(extent_px)}")


@dataclass(frozen=True)
class Track:
    """One track's frames (``views``, seeds = the frames' render seeds) and its spin truth."""

    views: ViewBatch
    time_s: np.ndarray
    spin_axis: np.ndarray
    spin_rate_deg_s: float


def frame_seeds(track_seed: int, frames: int) -> np.ndarray:
    """The 64-bit render/noise seed of each frame of a track."""
    return np.array([np.random.SeedSequence([track_seed, f]).generate_state(1, np.uint64)[0] for f in range(frames)],
                    dtype=np.uint64)


def draw_track(track_seed: int, sampling: TrackSampling, phase_deg: tuple[float, float],
               extent_px: tuple[float, float], max_offset_px: float, camera: PinholeCamera,
               radius_m: float) -> Track:
    """The frames of one track (see the module docstring for the motion), drawn from ``default_rng(track_seed)``."""
    rng = np.random.default_rng(track_seed)
    q0 = rng.standard_normal(4)
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    rate = rng.uniform(*sampling.spin_rate_deg_s)
    growth = rng.uniform(*sampling.extent_growth)
    extent0 = rng.uniform(extent_px[0], extent_px[1] / growth)
    offset = rng.uniform(-1.0, 1.0, 2)
    phase_rate = rng.uniform(-sampling.phase_rate_deg_s, sampling.phase_rate_deg_s)
    drift = phase_rate * sampling.duration_s
    phase0 = rng.uniform(phase_deg[0] + max(0.0, -drift), phase_deg[1] - max(0.0, drift))
    azimuth = rng.uniform(0.0, 2 * np.pi)

    t = np.arange(sampling.frames) * sampling.frame_interval_s
    attitude = rotation_about_axis(np.broadcast_to(axis, (len(t), 3)), np.radians(rate * t)) @ quat_to_matrix(
        q0 / np.linalg.norm(q0))
    ranges = _ranges(camera, radius_m, extent0, extent0 * growth, t / max(sampling.duration_s, 1e-300))
    room = max(0.0, min(camera.width, camera.height) / 2.0 - extent0 * growth / 2.0 - 1.0)
    shift = offset * min(max_offset_px, room)
    ray = camera.pixel_rays(np.array(camera.cx + shift[0]), np.array(camera.cy + shift[1]))
    pos = ray[None, :] * ranges[:, None]
    sun = sun_direction_at_phase(-pos, np.radians(phase0 + phase_rate * t), np.full(len(t), azimuth))
    return Track(ViewBatch(attitude, pos, sun, frame_seeds(track_seed, sampling.frames)), t, axis, float(rate))


def _ranges(camera: PinholeCamera, radius_m: float, extent_start: float, extent_end: float,
            fraction: np.ndarray) -> np.ndarray:
    """Ranges (m) closing linearly in time from the range at ``extent_start`` to the range at ``extent_end``."""
    start = float(camera.range_for_extent(radius_m, extent_start))
    end = float(camera.range_for_extent(radius_m, extent_end))
    return start + (end - start) * fraction


def spin_from_attitudes(r_cam_obj: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Spin axes [N-1, 3] (camera frame) and rates [N-1] (deg/s) from consecutive attitudes [N, 3, 3].

    The relative rotation R_{f+1} R_f^T is the step about the fixed axis; its angle is
    acos((trace - 1) / 2) and its axis the antisymmetric part (valid for steps under 180 deg).
    """
    step = r_cam_obj[1:] @ np.transpose(r_cam_obj[:-1], (0, 2, 1))
    angle = np.arccos(np.clip((np.trace(step, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.stack([step[:, 2, 1] - step[:, 1, 2], step[:, 0, 2] - step[:, 2, 0], step[:, 1, 0] - step[:, 0, 1]], 1)
    norm = np.linalg.norm(axis, axis=1, keepdims=True)
    return axis / np.where(norm > 0, norm, 1.0), np.degrees(angle) / dt_s
