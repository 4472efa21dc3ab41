"""Seed 001's test scenarios as synthetic image sequences with ground-truth poses.

World frame = the target's non-rotating frame (origin at the target, z its principal
axis). The camera sits at azimuth a from the principal axis, c = d (sin a, 0, cos a), and
looks at the target (OpenCV axes; image down = -z projected); the target spins at
``spin_deg_s`` about z. Test I (``approach``): d from 10 m to 4 m at 2 cm/s at a fixed
azimuth (the seed's sketch: 90 deg). Test II (``flyaround``): d = 5.9 m, a from 86 to 50 deg
and back to 77 deg at ``azimuth_rate_deg_s``. Frames at ``frame_rate_hz``.

The default camera is the seed's WFOV camera (2048 x 2048, 5.5 um pixels, 12.5 mm: 47 deg);
``render_width`` renders fewer pixels with the same field of view (larger pixels).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from prlearn.catalog import CatalogObject
from prlearn.errors import require
from prlearn.files import write_csv, write_png
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import matrix_to_quat, rotation_about_axis
from prlearn.render.dataset import make_renderer
from prlearn.render.sensor import SensorModel
from prlearn.render.variant import use_variant
from prlearn.render.views import ViewBatch

TESTS = ("approach", "flyaround")


@dataclass(frozen=True)
class CameraConfig:
    """The seed's WFOV camera; ``render_width`` pixels across with the same field of view."""

    width: int = 2048
    pixel_pitch_m: float = 5.5e-6
    focal_length_m: float = 12.5e-3
    render_width: int = 1024  # same field of view, fewer pixels (2048 for the full size)

    def camera(self) -> PinholeCamera:
        require(self.render_width >= 16, "camera.render_width: must be >= 16")
        pitch = self.pixel_pitch_m * self.width / self.render_width
        return PinholeCamera(self.render_width, self.render_width, self.focal_length_m, pitch)


@dataclass(frozen=True)
class ScenarioConfig:
    """One test's motion (see the module docstring); ``duration_s`` None = the whole manoeuvre."""

    test: str = "approach"
    frame_rate_hz: float = 1.0
    duration_s: float | None = None  # null: the whole manoeuvre (300 s approach, 126 s fly-around)
    start_range_m: float = 10.0
    end_range_m: float = 4.0
    approach_speed_m_s: float = 0.02
    approach_azimuth_deg: float = 90.0
    flyaround_range_m: float = 5.9
    azimuth_path_deg: tuple[float, ...] = (86.0, 50.0, 77.0)
    azimuth_rate_deg_s: float = 0.5
    spin_deg_s: float = 1.0  # about the principal axis
    sun_world: tuple[float, float, float] = (0.6, -0.5, 0.6)  # toward the sun, target frame

    def __post_init__(self) -> None:
        require(self.test in TESTS, f"scenario.test: must be one of {TESTS}, got {self.test!r}")
        require(self.frame_rate_hz > 0, "scenario.frame_rate_hz: must be > 0")

    def manoeuvre_s(self) -> float:
        if self.test == "approach":
            return (self.start_range_m - self.end_range_m) / self.approach_speed_m_s
        return float(np.abs(np.diff(self.azimuth_path_deg)).sum() / self.azimuth_rate_deg_s)

    def times(self) -> np.ndarray:
        total = self.manoeuvre_s() if self.duration_s is None else min(self.duration_s, self.manoeuvre_s())
        return np.arange(0.0, total + 1e-9, 1.0 / self.frame_rate_hz)

    def check_clearance(self, bounding_radius_m: float, target: str) -> None:
        """A one-line error if the camera comes inside the target's bounding sphere (ranges set for another size)."""
        closest = float(self.range_and_azimuth(self.times())[0].min())
        require(closest > bounding_radius_m,
                f"scenario: the {self.test} comes to {closest:.3g} m of {target}'s centre, inside its bounding sphere "
                f"({bounding_radius_m:.3g} m); set scenario.start_range_m, end_range_m and flyaround_range_m for it")

    def range_and_azimuth(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.test == "approach":
            return self.start_range_m - self.approach_speed_m_s * t, np.full_like(t, self.approach_azimuth_deg)
        path = np.asarray(self.azimuth_path_deg, dtype=float)
        knots = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(path)) / self.azimuth_rate_deg_s)])
        return np.full_like(t, self.flyaround_range_m), np.interp(t, knots, path)


def range_span(scenarios: list[ScenarioConfig]) -> tuple[float, float]:
    """The nearest and farthest range (m) of the target over every frame of ``scenarios``."""
    ranges = np.concatenate([s.range_and_azimuth(s.times())[0] for s in scenarios])
    return float(ranges.min()), float(ranges.max())


@dataclass(frozen=True)
class Sequence:
    """Ground truth per frame: times [N], R_cam_obj [N, 3, 3], target origin in the camera frame [N, 3], sun [N, 3]."""

    times: np.ndarray
    r_cam_obj: np.ndarray
    t_cam: np.ndarray
    sun_cam: np.ndarray


def camera_rotation(position_world: np.ndarray) -> np.ndarray:
    """R_cam_world of a camera at ``position_world`` looking at the origin, image down along -z (world)."""
    z = -position_world / np.linalg.norm(position_world)
    down = np.array([0.0, 0.0, -1.0])
    y = down - (down @ z) * z
    y /= np.linalg.norm(y)
    return np.stack([np.cross(y, z), y, z])


def ground_truth(config: ScenarioConfig) -> Sequence:
    """The per-frame poses of a scenario."""
    t = config.times()
    distance, azimuth = config.range_and_azimuth(t)
    a = np.radians(azimuth)
    positions = distance[:, None] * np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=1)
    r_cam_world = np.stack([camera_rotation(p) for p in positions])
    spin = rotation_about_axis(np.array([0.0, 0.0, 1.0]), np.radians(config.spin_deg_s) * t)
    sun = np.asarray(config.sun_world, dtype=float)
    sun = sun / np.linalg.norm(sun)
    return Sequence(t, r_cam_world @ spin, np.einsum("nij,nj->ni", r_cam_world, -positions),
                    np.einsum("nij,j->ni", r_cam_world, sun))


#: The tracking camera's sensor: a crisp optic, the defaults' noise and exposure.
FRAME_SENSOR = SensorModel("crisp", psf_sigma_px=0.7)

POSE_COLUMNS = ["frame", "time_s", "range_m", "t_x", "t_y", "t_z", "q_w", "q_x", "q_y", "q_z", "sun_x", "sun_y",
                "sun_z", "file"]


def render_sequence(target: CatalogObject, camera: PinholeCamera, sequence: Sequence, out: Path, spp: int = 4,
                    variant: str = "auto", sensor: SensorModel = FRAME_SENSOR,
                    seed: int = 0, batch: int = 4, progress: bool = True) -> list[dict]:
    """Render the frames to ``out/frames/*.png`` (16-bit, sensor model applied) and ``out/poses.csv``."""
    variant = use_variant(variant)
    render = make_renderer(target, camera, spp, variant)
    (out / "frames").mkdir(parents=True, exist_ok=True)
    rows, quats = [], matrix_to_quat(sequence.r_cam_obj)
    for start in tqdm(range(0, len(sequence.times), batch), desc=f"render {out.name}", disable=not progress):
        idx = np.arange(start, min(start + batch, len(sequence.times)))
        views = ViewBatch(sequence.r_cam_obj[idx], sequence.t_cam[idx], sequence.sun_cam[idx], seed * 100003 + idx)
        images = sensor.apply(render(views).radiance, [np.random.default_rng([seed, int(i)]) for i in idx])
        for i, image in zip(idx, images):
            name = f"frames/{i:05d}.png"
            write_png(out / name, image)
            rows.append({"frame": int(i), "time_s": float(sequence.times[i]),
                         "range_m": float(np.linalg.norm(sequence.t_cam[i])),
                         **dict(zip(("t_x", "t_y", "t_z"), map(float, sequence.t_cam[i]))),
                         **dict(zip(("q_w", "q_x", "q_y", "q_z"), map(float, quats[i]))),
                         **dict(zip(("sun_x", "sun_y", "sun_z"), map(float, sequence.sun_cam[i]))), "file": name})
    write_csv(out / "poses.csv", rows, POSE_COLUMNS)
    return rows
