"""Model-to-image matching and PnP tracking (seed 001, section 2.3).

Per frame: the key-feature model is projected with the predicted pose; points behind the
camera, outside the image or hidden by the target's own mesh (a Mitsuba ray from the
camera hits the surface before the point) are dropped; the remaining projections are paired
one-to-one with image points within ``gate_px`` by the assignment of least total distance
(``scipy.optimize.linear_sum_assignment``: the seed's nearest-point rule, made one-to-one so
that two model points never share an image point). EPnP (OpenCV ``SOLVEPNP_EPNP``) inside
RANSAC rejects outliers, and a Levenberg-Marquardt refinement (``solvePnPRefineLM``) on the
inliers always follows. A constant-velocity model predicts the next pose. The track is
*lost* on a frame with fewer than ``min_matches`` pairs, fewer than ``min_inliers`` inliers,
a failed solve, or a solution that jumps from the prediction by more than ``max_jump_deg``
or ``max_jump_fraction`` of the range (a wrong local minimum, not motion). A lost frame has
no pose (nothing is fabricated), and the next frame is re-initialised from the perturbed
truth, which is counted and reported. Each frame matches and solves ``passes`` times, the
later passes from the previous solution with the gate halved each time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import mitsuba as mi
import numpy as np
from scipy.optimize import linear_sum_assignment

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import rotation_about_axis
from prlearn.pose.features import FeatureConfig, image_points
from prlearn.pose.keyfeatures import KeyFeatureModel


@dataclass(frozen=True)
class TrackerConfig:
    """Matching gate and PnP settings (pixels of the rendered image)."""

    gate_px: float = 12.0
    min_matches: int = 6
    min_inliers: int = 5
    ransac_reprojection_px: float = 3.0
    ransac_iterations: int = 200
    init_rotation_deg: float = 2.0  # initialisation (and re-initialisation) from the truth perturbed by this ...
    init_position_fraction: float = 0.01  # ... and this fraction of the range
    occlusion_tolerance_m: float = 0.02
    max_jump_deg: float = 10.0
    max_jump_fraction: float = 0.1
    passes: int = 2
    seed: int = 0


@dataclass
class FrameResult:
    """One frame's estimate (None when lost), match counts and step timings (seconds)."""

    r_cam_obj: np.ndarray | None
    t_cam: np.ndarray | None
    matches: int
    inliers: int
    lost: bool
    reinitialised: bool
    times: dict


class Visibility:
    """Which model points the camera sees: ray casts against the target's Mitsuba scene (object frame)."""

    def __init__(self, scene: mi.Scene, tolerance_m: float):
        self.scene, self.tolerance = scene, tolerance_m

    def __call__(self, points: np.ndarray, r_cam_obj: np.ndarray, t_cam: np.ndarray) -> np.ndarray:
        origin = -r_cam_obj.T @ t_cam
        d = points - origin
        dist = np.linalg.norm(d, axis=1)
        d = d / dist[:, None]
        if mi.variant().startswith("scalar"):
            hits = np.array([self.scene.ray_intersect(mi.Ray3f(mi.Point3f(*origin), mi.Vector3f(*di))).t
                             for di in d])
        else:
            rays = mi.Ray3f(mi.Point3f(*[mi.Float(np.full(len(d), o)) for o in origin]),
                            mi.Vector3f(*[mi.Float(np.ascontiguousarray(d[:, k])) for k in range(3)]))
            hits = np.asarray(self.scene.ray_intersect(rays).t)
        return hits >= dist - self.tolerance


def project(camera: PinholeCamera, points: np.ndarray, r_cam_obj: np.ndarray, t_cam: np.ndarray):
    """Pixels [K, 2] and depth [K] of object-frame points."""
    p = points @ r_cam_obj.T + t_cam
    return camera.project(p), p[:, 2]


def perturbed(r_cam_obj: np.ndarray, t_cam: np.ndarray, config: TrackerConfig, rng: np.random.Generator):
    """Truth perturbed by ``init_rotation_deg`` about a random axis and ``init_position_fraction`` of range."""
    axis = rng.normal(size=3)
    turn = rotation_about_axis(axis, np.radians(config.init_rotation_deg))
    shift = rng.normal(size=3)
    shift *= config.init_position_fraction * np.linalg.norm(t_cam) / np.linalg.norm(shift)
    return turn @ r_cam_obj, t_cam + shift


def solve_pose(object_points: np.ndarray, image_points_uv: np.ndarray, camera: PinholeCamera,
               config: TrackerConfig):
    """EPnP inside RANSAC, then LM refinement on the inliers: (R_cam_obj, t_cam, inlier count), or None."""
    k = camera.intrinsics
    obj, img = object_points.astype(np.float64), image_points_uv.astype(np.float64)
    cv2.setRNGSeed(config.seed)
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(obj, img, k, None, iterationsCount=config.ransac_iterations,
                                                 reprojectionError=config.ransac_reprojection_px, confidence=0.999,
                                                 flags=cv2.SOLVEPNP_EPNP)
    if not ok or inliers is None or len(inliers) < config.min_inliers:
        return None
    inl = inliers.ravel()
    rvec, tvec = cv2.solvePnPRefineLM(obj[inl], img[inl], k, None, rvec, tvec)
    return cv2.Rodrigues(rvec)[0], tvec.ravel(), len(inl)


class Tracker:
    """Frame-to-frame tracking of one key-feature model with a constant-velocity prediction."""

    def __init__(self, model: KeyFeatureModel, camera: PinholeCamera, visibility: Visibility,
                 config: TrackerConfig = TrackerConfig(), features: FeatureConfig = FeatureConfig()):
        self.model, self.camera, self.visibility = model, camera, visibility
        self.config, self.features = config, features
        self.rng = np.random.default_rng(config.seed)
        self.history: list[tuple[np.ndarray, np.ndarray]] = []
        self.needs_init = True

    def predict(self) -> tuple[np.ndarray, np.ndarray]:
        (r1, t1) = self.history[-1]
        if len(self.history) < 2:
            return r1, t1
        r0, t0 = self.history[-2]
        dr = r1 @ r0.T
        return dr @ r1, dr @ t1 + (t1 - dr @ t0)

    def match(self, points_uv: np.ndarray, r_pred: np.ndarray, t_pred: np.ndarray, gate_px: float):
        uv, depth = project(self.camera, self.model.points, r_pred, t_pred)
        inside = (depth > 0) & (uv[:, 0] >= 0) & (uv[:, 1] >= 0) & (uv[:, 0] <= self.camera.width - 1) \
            & (uv[:, 1] <= self.camera.height - 1)
        candidates = np.flatnonzero(inside)
        if len(candidates) and len(points_uv):
            candidates = candidates[self.visibility(self.model.points[candidates], r_pred, t_pred)]
        if not len(candidates) or not len(points_uv):
            return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
        cost = np.linalg.norm(uv[candidates, None, :] - points_uv[None, :, :], axis=2)
        rows, cols = linear_sum_assignment(np.where(cost <= gate_px, cost, 1e6))
        keep = cost[rows, cols] <= gate_px
        return candidates[rows[keep]], cols[keep]

    def step(self, image: np.ndarray, truth: tuple[np.ndarray, np.ndarray]) -> FrameResult:
        times = {}
        reinit = self.needs_init
        if self.needs_init:
            self.history = [perturbed(*truth, self.config, self.rng)]
            self.needs_init = False
        start = time.perf_counter()
        points = image_points(image, self.features)
        times["features_s"] = time.perf_counter() - start
        r_pred, t_pred = self.predict()
        times["matching_s"] = times["pnp_s"] = 0.0
        solved, pose, gate = None, (r_pred, t_pred), self.config.gate_px
        for _ in range(self.config.passes):
            start = time.perf_counter()
            model_idx, image_idx = self.match(points, *pose, gate)
            times["matching_s"] += time.perf_counter() - start
            start = time.perf_counter()
            attempt = None
            if len(model_idx) >= self.config.min_matches:
                attempt = solve_pose(self.model.points[model_idx], points[image_idx], self.camera, self.config)
            times["pnp_s"] += time.perf_counter() - start
            if attempt is None:
                break
            solved, pose, gate = attempt, attempt[:2], gate / 2
        if solved is None:
            self.needs_init = True
            return FrameResult(None, None, len(model_idx), 0, True, reinit, times)
        r, t, inliers = solved
        jump = np.degrees(np.arccos(np.clip((np.trace(r @ r_pred.T) - 1) / 2, -1, 1)))
        if jump > self.config.max_jump_deg or np.linalg.norm(t - t_pred) > self.config.max_jump_fraction * np.linalg.norm(
                t_pred):
            self.needs_init = True
            return FrameResult(None, None, len(model_idx), inliers, True, reinit, times)
        self.history = (self.history + [(r, t)])[-2:]
        return FrameResult(r, t, len(model_idx), inliers, False, reinit, times)
