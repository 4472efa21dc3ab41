"""A check of a pose against the image by rendering: how well does the target, drawn at the estimate, match it?

The inlier count alone does not tell a near-symmetric target's wrong solutions from the
right one (`docs/pose.md`: a hexagonal body turned by a few degrees keeps as many inliers),
and a track that slides a few degrees a frame stays inside the jump limits. The image
does tell them apart: the target is rendered at each candidate pose, lit by the sun
(its direction in the camera frame, which a spacecraft knows from its own attitude and the
ephemeris), with the batched renderer of the datasets (:mod:`prlearn.render.raycast`), and
compared with the frame.

Both sides are compared at a reduced resolution with the camera's field of view, chosen
per frame so that the target spans about ``target_extent_px`` reduced pixels whatever its
range (the frame is averaged over blocks of ``factor`` x ``factor`` pixels, :func:`block_factor`,
and the render takes ``spp`` samples per reduced pixel, so a thin bright rim is averaged
alike on both sides). A fixed reduction would either cost most at close range or leave the
far target too few pixels to judge its range by: 1 % of range is 1 % of the target's width.
The score is the normalised cross-correlation (NCC, in [-1, 1]) of the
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

    target_extent_px: float = 48.0  # the target's width at the comparison's resolution (the frame is block-averaged)
    spp: int = 8  # render samples per reduced pixel
    level: float = 0.1  # frame pixels above this share of its 99.9th percentile over the background are target

    def __post_init__(self) -> None:
        require(self.target_extent_px >= 8, f"appearance.target_extent_px: must be >= 8, got {self.target_extent_px}")
        require(self.spp >= 1, f"appearance.spp: must be >= 1, got {self.spp}")
        require(0 < self.level < 1, f"appearance.level: must be in (0, 1), got {self.level}")


def block_mean(image: np.ndarray, factor: int) -> np.ndarray:
    """The image averaged over ``factor`` x ``factor`` blocks, the blocks centred on the frame (the remainder split
    evenly between both edges, :func:`block_factor`), so the reduced frame keeps the frame's principal point."""
    img = np.asarray(image, dtype=np.float64)
    h, w = (img.shape[0] // factor) * factor, (img.shape[1] // factor) * factor
    top, left = (img.shape[0] - h) // 2, (img.shape[1] - w) // 2
    img = img[top:top + h, left:left + w]
    return img.reshape(h // factor, factor, w // factor, factor).mean(axis=(1, 3))


def block_factor(camera: PinholeCamera, extent_px: float, target_extent_px: float) -> int:
    """The block size nearest to ``extent_px / target_extent_px`` whose remainder splits evenly between both edges
    of the frame on both axes (so the reduced camera, centred like every pinhole camera here, sees the averaged frame
    without a shift; :func:`block_mean`)."""
    ideal = max(1.0, extent_px / target_extent_px)
    fits = [f for f in range(1, int(2 * ideal) + 2)
            if (camera.width - (camera.width // f) * f) % 2 == 0 and (camera.height - (camera.height // f) * f) % 2 == 0]
    return min(fits, key=lambda f: (abs(f - ideal), f))


def ncc(a: np.ndarray, b: np.ndarray) -> float:
    """Normalised cross-correlation of two equal-size samples (0 where either is constant)."""
    a, b = a - a.mean(), b - b.mean()
    norm = np.sqrt((a @ a) * (b @ b))
    return float(a @ b / norm) if norm > 0 else 0.0


class AppearanceCheck:
    """Render-and-compare scores of candidate poses of ``target`` in frames of ``camera`` (module docstring)."""

    def __init__(self, target: CatalogObject, camera: PinholeCamera, variant: str,
                 config: AppearanceConfig = AppearanceConfig()):
        self.target, self.camera, self.variant, self.config = target, camera, variant, config
        self.renderers = {}  # block factor -> batched renderer of the reduced camera

    def frame(self, image: np.ndarray, range_m: float) -> tuple[np.ndarray, int]:
        """The frame at the comparison's resolution for a target at ``range_m`` (the prediction's), its background
        (median) removed, and its block factor; prepare once, score many."""
        extent = float(self.camera.extent_px(self.target.bounding_radius_m, max(range_m, 1.01 * self.target.bounding_radius_m)))
        factor = block_factor(self.camera, extent, self.config.target_extent_px)
        small = block_mean(image, factor)
        return small - np.median(small), factor

    def _renderer(self, factor: int):
        if factor not in self.renderers:
            c = self.camera
            small = PinholeCamera(c.width // factor, c.height // factor, c.focal_length_m, c.pixel_pitch_m * factor)
            self.renderers[factor] = make_renderer(self.target, small, self.config.spp, self.variant)
        return self.renderers[factor]

    def scores(self, frame: tuple[np.ndarray, int], poses: list[tuple[np.ndarray, np.ndarray]],
               sun_cam: np.ndarray) -> np.ndarray:
        """NCC [len(poses)] of the prepared ``frame`` with the target rendered at each (R_cam_obj, t_cam), lit from
        ``sun_cam`` (unit vector toward the sun, camera frame), all in one batched pass."""
        if not poses:
            return np.zeros(0)
        image, factor = frame
        n = len(poses)
        views = ViewBatch(np.stack([p[0] for p in poses]), np.stack([p[1] for p in poses]),
                          np.repeat(np.asarray(sun_cam, dtype=float)[None], n, axis=0), np.arange(n))
        rendered = self._renderer(factor)(views)
        target = image > self.config.level * np.percentile(image, 99.9)
        out = []
        for radiance, coverage in zip(rendered.radiance, rendered.coverage):
            region = target | (coverage > 0)
            out.append(ncc(image[region], radiance[region].astype(np.float64)))
        return np.array(out)
