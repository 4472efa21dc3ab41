"""Which key-feature model points the image detector finds: measured on renders of the target mesh itself.

Harris3D responds to mesh curvature everywhere, while the tracker's detector
(:mod:`prlearn.pose.features`: segment ends and corners) fires on the outline and on sharp
edges: on the seed's target four of five visible Harris3D points have no image point within
2 px (`docs/pose.md`), and each such point is one more chance of a wrong pair. Following the
view-synthesis selection of stable keypoints (Lepetit and Fua, "Keypoint recognition using
randomized trees", IEEE PAMI 28(9), 2006: keep the points detected most often over synthetic
views), every model point's *detection rate* is measured on ``views`` renders of the target
with the tracker's camera, sensor and detector:

- the target's attitude uniform on SO(3), its centre on the optical axis at a range drawn
  uniformly in the given interval (the mission's planned ranges, not any test's poses);
- the sun at a phase angle uniform in [0, ``max_phase_deg``] (angle between the directions
  from the target to the sun and to the camera), at a uniform azimuth about the line of sight;
- a point counts in a view where it projects inside the frame and is not hidden by the mesh
  (:class:`prlearn.pose.tracker.Visibility`), and is detected there when an image point lies
  within ``radius_px`` of its projection (by default a sixth of the tracker's matching gate).

:func:`detectable_model` keeps the points detected in at least ``min_rate`` of the views that
see them, and :func:`reduced_model` also moves each to where the detector finds it (``relocate``:
the median of the surface points under its image points, :meth:`Detections.where_found`), since
a Harris3D point is a mesh vertex somewhere in a feature's neighbourhood while the detector fires
at the feature itself. Only the mesh, the camera and the detector are used: what a user has when building
a model. The views also tell how many of the kept points a view finds
(:meth:`Detections.found_per_view`): a model that leaves fewer than the tracker's
``min_matches`` in most views cannot be tracked (on the mock-up at 1024 px a rate of 0.3 keeps
40 points and tracks; 0.4 keeps 24 and loses most frames: `docs/pose.md`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from tqdm import tqdm

from prlearn.catalog import CatalogObject
from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import random_rotations
from prlearn.pose.features import FeatureConfig, image_points
from prlearn.pose.keyfeatures import KeyFeatureModel
from prlearn.render.dataset import make_renderer
from prlearn.render.sensor import SensorModel
from prlearn.render.views import ViewBatch


@dataclass(frozen=True)
class DetectabilityConfig:
    """The synthetic views of the detection-rate measurement and the rate a kept point needs."""

    models: tuple[str, ...] = ("harris3d",)  # the key-feature models (by name) reduced to their detectable points
    min_rate: float | None = 0.3  # keep points detected in at least this share of the views that see them; null: all
    views: int = 64
    radius_px: float | None = None  # an image point this close (rendered pixels) to the projection detects the
    # point; null: a sixth of the tracker's gate (2 px at the default 12 px), so it scales with the render width
    max_phase_deg: float = 90.0
    min_found: int = 8  # the median view must still find this many kept points (tracker.min_matches 6, and 2 for
    # RANSAC's outliers), else the rate is lowered to the largest that does, or nothing is dropped (chosen_rate)
    relocate: bool = True  # move each kept point to where the detector finds it on the surface (median over views)
    seed: int = 0
    batch: int = 8  # views rendered per batch

    def __post_init__(self) -> None:
        require(self.min_rate is None or 0 < self.min_rate <= 1,
                f"detectability.min_rate: must be in (0, 1] or null, got {self.min_rate}")
        require(self.views >= 1, f"detectability.views: must be >= 1, got {self.views}")
        require(self.radius_px is None or self.radius_px > 0,
                f"detectability.radius_px: must be > 0 or null, got {self.radius_px}")
        require(0 <= self.max_phase_deg < 180,
                f"detectability.max_phase_deg: must be in [0, 180), got {self.max_phase_deg}")
        require(self.batch >= 1, f"detectability.batch: must be >= 1, got {self.batch}")
        require(self.min_found >= 1, f"detectability.min_found: must be >= 1, got {self.min_found}")

    def radius(self, gate_px: float) -> float:
        """The detection radius in rendered pixels for a tracker matching within ``gate_px``."""
        return self.radius_px if self.radius_px is not None else gate_px / 6.0


def synthetic_views(config: DetectabilityConfig, ranges_m: tuple[float, float]) -> ViewBatch:
    """The measurement's views (module docstring): random attitudes, ranges and sun directions, camera frame."""
    near, far = ranges_m
    require(0 < near <= far, f"detectability: ranges must satisfy 0 < near <= far, got {ranges_m}")
    rng = np.random.default_rng(config.seed)
    n = config.views
    r_cam_obj = random_rotations(rng, n)
    t_cam = np.zeros((n, 3))
    t_cam[:, 2] = rng.uniform(near, far, n)
    phase = np.radians(rng.uniform(0.0, config.max_phase_deg, n))
    azimuth = rng.uniform(0.0, 2 * np.pi, n)
    # toward the camera is -z in the camera frame; the sun is turned from it by the phase angle
    sun = np.stack([np.sin(phase) * np.cos(azimuth), np.sin(phase) * np.sin(azimuth), -np.cos(phase)], axis=1)
    return ViewBatch(r_cam_obj, t_cam, sun, np.arange(n))


@dataclass(frozen=True)
class Detections:
    """Per synthetic view and model point [V, K]: the view sees the point (``seen``); it also finds it (``found``)."""

    seen: np.ndarray
    found: np.ndarray
    #: [V, K, 3]: where a found point's image point lies on the target: the object-frame point hit by the ray
    #: through the image point nearest its projection (NaN: not found, or the ray misses)
    hits: np.ndarray

    @property
    def rates(self) -> np.ndarray:
        """Per point [K]: the share of the views that see it in which it is found (NaN: never seen)."""
        seen = self.seen.sum(axis=0)
        return np.where(seen > 0, self.found.sum(axis=0) / np.maximum(seen, 1), np.nan)

    def found_per_view(self, keep: np.ndarray) -> np.ndarray:
        """Per view [V]: how many of the points ``keep`` (boolean [K]) it finds."""
        return self.found[:, keep].sum(axis=1)

    def where_found(self, points: np.ndarray) -> np.ndarray:
        """Each point [K, 3] moved to the median (per axis, over the views that find it) of the surface points its
        image points lie on: the 3D feature the detector fires on, rather than the mesh point that predicted it;
        a point never found, or whose rays all miss, stays where it is."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a point never found: an all-NaN column, kept below
            median = np.nanmedian(self.hits, axis=0)
        return np.where(np.isfinite(median), median, points)


def detections(points: np.ndarray, target: CatalogObject, camera: PinholeCamera, visibility, sensor: SensorModel,
               features: FeatureConfig, config: DetectabilityConfig, ranges_m: tuple[float, float],
               gate_px: float = 12.0, spp: int = 4, variant: str = "llvm_ad_rgb", progress: bool = False) -> Detections:
    """Which model points [K] each synthetic view sees and finds. ``visibility`` is a
    :class:`prlearn.pose.tracker.Visibility` of the target's scene; ``gate_px`` the tracker's matching gate
    (:meth:`DetectabilityConfig.radius`)."""
    views = synthetic_views(config, ranges_m)
    render = make_renderer(target, camera, spp, variant)
    seen, found, hits = [], [], []
    for start in tqdm(range(0, config.views, config.batch), desc="detectability", disable=not progress):
        idx = np.arange(start, min(start + config.batch, config.views))
        images = sensor.apply(render(views[idx]).radiance, [np.random.default_rng([config.seed, int(i)]) for i in idx])
        for i, image in zip(idx, images):
            sees, detected, hit = _detected_in_view(points, image, views.r_cam_obj[i], views.pos_cam[i], camera,
                                                    visibility, features, config.radius(gate_px))
            seen.append(sees)
            found.append(detected)
            hits.append(hit)
    return Detections(np.array(seen), np.array(found), np.array(hits))


def _detected_in_view(points, image, r_cam_obj, t_cam, camera: PinholeCamera, visibility, features, radius_px):
    """Boolean [K] pairs: the point is seen in this view; it is seen and an image point lies within ``radius_px``;
    and [K, 3] the surface point under that image point (NaN where not found)."""
    hits = np.full(points.shape, np.nan)
    p = points @ r_cam_obj.T + t_cam
    uv = camera.project(p)
    sees = (p[:, 2] > 0) & (uv[:, 0] >= 0) & (uv[:, 1] >= 0) & (uv[:, 0] <= camera.width - 1) \
        & (uv[:, 1] <= camera.height - 1)
    if sees.any():
        sees[sees] = visibility(points[sees], r_cam_obj, t_cam)
    if not sees.any():
        return sees, sees, hits
    low, high = np.floor(uv[sees].min(axis=0)), np.ceil(uv[sees].max(axis=0))
    grow = 0.5 * (high - low).max() + 4 * radius_px  # the detector sees the target's outline around the points
    u0, v0 = np.clip(low - grow, 0, [camera.width, camera.height]).astype(int)
    u1, v1 = np.clip(high + grow, 0, [camera.width, camera.height]).astype(int)
    detected = image_points(image, features, (int(u0), int(v0), int(u1), int(v1)))
    if not len(detected):
        return sees, np.zeros_like(sees), hits
    distance, nearest = cKDTree(detected).query(uv)
    found = sees & (distance <= radius_px)
    if found.any():
        uv_found = detected[nearest[found]]
        hits[found] = visibility.surface_points(camera.pixel_rays(uv_found[:, 0], uv_found[:, 1]), r_cam_obj, t_cam)
    return sees, found, hits


def detectable(rates: np.ndarray, min_rate: float) -> np.ndarray:
    """Boolean [K]: the points found in at least ``min_rate`` of the views that see them."""
    return np.nan_to_num(rates, nan=0.0) >= min_rate


def detectable_model(model: KeyFeatureModel, rates: np.ndarray, min_rate: float) -> KeyFeatureModel:
    """The model's points found in at least ``min_rate`` of the views that see them (same name)."""
    keep = detectable(rates, min_rate)
    require(keep.sum() >= 4, f"detectability.min_rate: only {int(keep.sum())} of the {len(rates)} points of model "
            f"{model.name!r} are detected in >= {min_rate:.0%} of the views (PnP needs 4); lower it, raise "
            "detectability.radius_px (its default scales with tracker.gate_px), or set it null")
    return KeyFeatureModel(model.name, model.points[keep])


def chosen_rate(found: Detections, min_rate: float, min_found: int) -> float:
    """``min_rate``, or the largest lower rate at which the median view still finds ``min_found`` of the kept points;
    0 (every point kept) where even the whole model's median view finds fewer: a reduction never leaves a model
    with fewer points to match than the detector offers, and where it offers too few, the detection rates say
    nothing worth acting on. A rate of 0.3 keeps 8 a view on the mock-up at 1024 px; 0.4 keeps 5 and loses most
    frames (`docs/pose.md`)."""
    rates = found.rates
    every = np.isfinite(rates)
    if np.median(found.found_per_view(every)) < min_found:
        return 0.0
    lower = np.unique(rates[every & (rates < min_rate) & (rates > 0)])[::-1]
    for rate in (min_rate, *lower):
        if np.median(found.found_per_view(detectable(rates, rate))) >= min_found:
            return float(rate)
    return 0.0


def reduced_model(model: KeyFeatureModel, found: Detections,
                  config: DetectabilityConfig) -> tuple[KeyFeatureModel, float]:
    """``model`` reduced to the points found in at least :func:`chosen_rate` of the views that see them, each moved
    to where the detector finds it (:meth:`Detections.where_found`) when ``config.relocate``; and that rate."""
    points = found.where_found(model.points) if config.relocate else model.points
    rate = chosen_rate(found, config.min_rate, config.min_found)
    return detectable_model(KeyFeatureModel(model.name, points), found.rates, rate), rate
