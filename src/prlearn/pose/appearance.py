"""A check of a pose against the image by rendering: how well does the target, drawn at the estimate, match it?

The inlier count alone does not tell a near-symmetric target's wrong solutions from the
right one (`docs/pose.md`: a hexagonal body turned by a few degrees keeps as many inliers),
and a track that slides a few degrees a frame stays inside the jump limits. The image
does tell them apart: the target is rendered at each candidate pose, lit by the sun
(its direction in the camera frame, which a spacecraft knows from its own attitude and the
ephemeris), with the batched renderer of the datasets (:mod:`prlearn.render.raycast`), and
compared with the frame.

Both sides are compared at a reduced resolution, ``width_px`` across with the camera's
field of view (the frame is averaged over blocks of ``factor`` x ``factor`` pixels,
:func:`block_factor`, and the render takes ``spp`` samples per reduced pixel, so a thin bright
rim is averaged alike on both sides). The score is the normalised cross-correlation (NCC, in [-1, 1]) of the
background-subtracted frame and the rendered radiance over the pixels where either shows
the target (rendered coverage > 0, or the frame above ``level`` of its 99.9th percentile):
invariant to exposure, albedo scale and background level, so the renderer's units never
meet the sensor's. Measured on the mock-up at 512 px (spp 16 at 128 px): 0.97-1.00 at the
true pose, 0.76-0.98 three degrees off, 0.55-0.95 six degrees off (`docs/pose.md`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from prlearn.catalog import CatalogObject
from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.render.dataset import make_renderer
from prlearn.render.views import ViewBatch


@dataclass(frozen=True)
class AppearanceConfig:
    """Resolution, samples and target threshold of the render-and-compare score."""

    width_px: int = 128  # the comparison's width (the camera's field of view): the frame is block-averaged to it
    spp: int = 8  # render samples per reduced pixel
    level: float = 0.1  # frame pixels above this share of its 99.9th percentile over the background are target

    def __post_init__(self) -> None:
        require(self.width_px >= 16, f"appearance.width_px: must be >= 16, got {self.width_px}")
        require(self.spp >= 1, f"appearance.spp: must be >= 1, got {self.spp}")
        require(0 < self.level < 1, f"appearance.level: must be in (0, 1), got {self.level}")


def block_mean(image: np.ndarray, factor: int) -> np.ndarray:
    """The image averaged over ``factor`` x ``factor`` blocks (rows and columns past the last whole block dropped)."""
    h, w = (np.asarray(image).shape[0] // factor) * factor, (np.asarray(image).shape[1] // factor) * factor
    img = np.asarray(image, dtype=np.float64)[:h, :w]
    return img.reshape(h // factor, factor, w // factor, factor).mean(axis=(1, 3))


def block_factor(camera: PinholeCamera, width_px: int) -> int:
    """The block size nearest to ``camera.width / width_px`` (not above it) that divides both sides of the frame.

    A whole number of blocks keeps the reduced camera's principal point on the averaged frame's
    (pixel j of the reduced frame is the mean of pixels f j .. f j + f - 1); a cropped remainder
    would shift the render against the frame by a fraction of a block.
    """
    factor = max(1, camera.width // width_px)
    while camera.width % factor or camera.height % factor:
        factor -= 1
    return factor


def ncc(a: np.ndarray, b: np.ndarray) -> float:
    """Normalised cross-correlation of two equal-size samples (0 where either is constant)."""
    a, b = a - a.mean(), b - b.mean()
    norm = np.sqrt((a @ a) * (b @ b))
    return float(a @ b / norm) if norm > 0 else 0.0


class AppearanceCheck:
    """Render-and-compare scores of candidate poses of ``target`` in frames of ``camera`` (module docstring)."""

    def __init__(self, target: CatalogObject, camera: PinholeCamera, variant: str,
                 config: AppearanceConfig = AppearanceConfig()):
        self.factor = block_factor(camera, config.width_px)
        self.small = PinholeCamera(camera.width // self.factor, camera.height // self.factor, camera.focal_length_m,
                                   camera.pixel_pitch_m * self.factor)
        self.render = make_renderer(target, self.small, config.spp, variant)
        self.config = config

    def frame(self, image: np.ndarray) -> np.ndarray:
        """The frame at the comparison's resolution, its background (median) removed; prepare once, score many."""
        small = block_mean(image, self.factor)
        return small - np.median(small)

    def scores(self, frame: np.ndarray, poses: list[tuple[np.ndarray, np.ndarray]], sun_cam: np.ndarray) -> np.ndarray:
        """NCC [len(poses)] of the prepared ``frame`` with the target rendered at each (R_cam_obj, t_cam), lit from
        ``sun_cam`` (unit vector toward the sun, camera frame), all in one batched pass."""
        if not poses:
            return np.zeros(0)
        n = len(poses)
        views = ViewBatch(np.stack([p[0] for p in poses]), np.stack([p[1] for p in poses]),
                          np.repeat(np.asarray(sun_cam, dtype=float)[None], n, axis=0), np.arange(n))
        rendered = self.render(views)
        target = frame > self.config.level * np.percentile(frame, 99.9)
        out = []
        for radiance, coverage in zip(rendered.radiance, rendered.coverage):
            region = target | (coverage > 0)
            out.append(ncc(frame[region], radiance[region].astype(np.float64)))
        return np.array(out)
