"""Model-to-image matching and PnP tracking (seed 001, section 2.3).

Per frame: the key-feature model is projected with the predicted pose; points behind the
camera, outside the image or hidden by the target's own mesh (a Mitsuba ray from the
camera hits the surface before the point) are dropped; the remaining projections are paired
one-to-one with image points within ``gate_px`` by the assignment of least total distance
(``scipy.optimize.linear_sum_assignment``: the seed's nearest-point rule, made one-to-one so
that two model points never share an image point). EPnP (OpenCV ``SOLVEPNP_EPNP``) inside
RANSAC rejects outliers, and a Levenberg-Marquardt refinement (``solvePnPRefineLM``) on the
inliers always follows. Each frame matches and solves ``passes`` times, the later passes
from the previous solution with the gate halved each time. A constant-velocity model of
the tracker's own estimates, its velocity smoothed over them (:class:`MotionModel`), predicts
the next pose, and while the track holds, a frame's estimate is the prediction moved
``pose_smoothing`` of the way to its solution (:meth:`Tracker.filtered`: an alpha-beta filter).

A solution that jumps from the prediction by more than ``max_jump_deg`` or
``max_jump_fraction`` of the range is a wrong local minimum, not motion. When the
prediction gives no acceptable solution (fewer than ``min_matches`` pairs, fewer than
``min_inliers`` inliers, a failed solve, a jump), the tracker re-acquires from what it
knows: roll hypotheses about the line of sight and small tilts around the prediction, with
a widened gate. Given the sun's direction (``step(image, sun_cam)``), every solution is also
checked against the image by rendering (:mod:`prlearn.pose.appearance`): re-acquisition
takes the candidate that renders most like the frame (else the most inliers), and a
solution whose score is below ``min_appearance`` counts as failed, like a jump. A frame
that fails that too is *lost*: it has no pose (nothing is fabricated), and the next is
predicted by coasting on the motion model.
While the track holds, features are detected only in a box around the predicted target
(``roi_margin``); the first frame and a lost frame's successor search the whole frame.
The truth is never seen by the tracker; the experiment gives it frame 0's perturbed truth
as its prior (as the seed initialised its tracker) and, only with the
diagnostic ``truth_resets``, the perturbed truth after every lost frame (counted).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import mitsuba as mi
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.transform import Rotation

from prlearn.errors import require
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.rotations import rotation_about_axis
from prlearn.pose.appearance import AppearanceCheck
from prlearn.pose.features import FeatureConfig, Roi, image_points
from prlearn.pose.keyfeatures import KeyFeatureModel


@dataclass(frozen=True)
class TrackerConfig:
    """Matching gate, PnP and re-acquisition settings (pixels of the rendered image)."""

    gate_px: float = 12.0
    min_matches: int = 6
    min_inliers: int = 5
    ransac_reprojection_px: float = 3.0
    ransac_iterations: int = 200
    init_rotation_deg: float = 2.0  # the first frame's prior: the truth perturbed by this ...
    init_position_fraction: float = 0.01  # ... and this fraction of the range (seed 001's initialisation)
    occlusion_tolerance_m: float = 0.02
    max_jump_deg: float = 10.0
    max_jump_fraction: float = 0.1
    passes: int = 2
    seed: int = 0
    roi_margin: float | None = 0.5  # features only in the predicted target's box grown by this fraction of its size
    # on every side (plus the re-acquisition gate); null: the whole frame. A lost frame's successor searches it all.
    velocity_smoothing: float = 0.1  # the motion model's velocity average (MotionModel; 1 = last two estimates only)
    pose_smoothing: float = 0.5  # a tracked frame's estimate: the prediction moved this share of the way to the
    # solution (an alpha-beta filter's alpha, Tracker.filtered); 1 = the solution as solved
    reacquire_gate_factor: float = 2.5  # re-acquisition after a lost frame: the gate widened by this ...
    reacquire_rolls: int = 12  # ... over this many roll hypotheses about the line of sight (360 deg / n apart) ...
    reacquire_tilt_deg: float = 6.0  # ... each also tilted by +-this about the camera's x and y axes
    truth_resets: bool = False  # diagnostic only (seed 001's protocol): a lost frame's successor starts from the
    # perturbed truth instead of re-acquiring; counted in summary.csv, never the default
    min_appearance: float | None = 0.8  # a solution's render-and-compare score (NCC with the frame,
    # prlearn.pose.appearance) must reach this, else it is a wrong solution; null: no check
    range_search: float | None = 0.02  # with the check: the range refined by render-and-compare within +-this
    # fraction (Tracker.refine_range); null: the PnP range as solved
    range_steps: int = 4  # candidates on each side of the solved range

    def __post_init__(self) -> None:
        require(self.reacquire_gate_factor >= 1, f"tracker.reacquire_gate_factor: must be >= 1, got {self.reacquire_gate_factor}")
        require(self.reacquire_rolls >= 1, f"tracker.reacquire_rolls: must be >= 1, got {self.reacquire_rolls}")
        require(self.roi_margin is None or self.roi_margin >= 0,
                f"tracker.roi_margin: must be >= 0 or null, got {self.roi_margin}")
        require(0 <= self.velocity_smoothing <= 1,
                f"tracker.velocity_smoothing: must be in [0, 1], got {self.velocity_smoothing}")
        require(0 < self.pose_smoothing <= 1, f"tracker.pose_smoothing: must be in (0, 1], got {self.pose_smoothing}")
        require(self.reacquire_tilt_deg >= 0, f"tracker.reacquire_tilt_deg: must be >= 0, got {self.reacquire_tilt_deg}")
        require(self.min_appearance is None or -1 <= self.min_appearance <= 1,
                f"tracker.min_appearance: must be in [-1, 1] or null, got {self.min_appearance}")
        require(self.range_search is None or 0 < self.range_search < 0.5,
                f"tracker.range_search: must be in (0, 0.5) or null, got {self.range_search}")
        require(self.range_steps >= 1, f"tracker.range_steps: must be >= 1, got {self.range_steps}")


@dataclass
class FrameResult:
    """One frame's estimate (None when lost), match counts, how it was found and step timings (seconds).

    ``reacquired``: the pose was found by re-acquisition (:meth:`Tracker.reacquire`), the
    motion model's prediction having failed. ``appearance``: the render-and-compare score of
    the estimate (:mod:`prlearn.pose.appearance`; NaN: lost, or no check).
    """

    r_cam_obj: np.ndarray | None
    t_cam: np.ndarray | None
    matches: int
    inliers: int
    lost: bool
    reacquired: bool
    times: dict
    appearance: float = float("nan")


class Visibility:
    """Which model points the camera sees: ray casts against the target's Mitsuba scene (object frame)."""

    def __init__(self, scene: mi.Scene, tolerance_m: float):
        self.scene, self.tolerance = scene, tolerance_m

    def __call__(self, points: np.ndarray, r_cam_obj: np.ndarray, t_cam: np.ndarray) -> np.ndarray:
        origin = -r_cam_obj.T @ t_cam
        d = points - origin
        dist = np.linalg.norm(d, axis=1)
        return self._hit_distance(origin, d / dist[:, None]) >= dist - self.tolerance

    def surface_points(self, rays_cam: np.ndarray, r_cam_obj: np.ndarray, t_cam: np.ndarray) -> np.ndarray:
        """Object-frame points [N, 3] where camera-frame unit rays [N, 3] from the camera first meet the target
        (NaN rows: a miss)."""
        origin = -r_cam_obj.T @ t_cam
        d = rays_cam @ r_cam_obj  # object frame: R^T d for each row
        t = self._hit_distance(origin, d)
        return np.where(np.isfinite(t)[:, None], origin + t[:, None] * d, np.nan)

    def _hit_distance(self, origin: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Distance [N] along object-frame unit ``directions`` from ``origin`` to the first hit (inf: a miss)."""
        if mi.variant().startswith("scalar"):
            return np.array([self.scene.ray_intersect(mi.Ray3f(mi.Point3f(*origin), mi.Vector3f(*di))).t
                             for di in directions], dtype=float)
        rays = mi.Ray3f(mi.Point3f(*[mi.Float(np.full(len(directions), o)) for o in origin]),
                        mi.Vector3f(*[mi.Float(np.ascontiguousarray(directions[:, k])) for k in range(3)]))
        return np.asarray(self.scene.ray_intersect(rays).t, dtype=float)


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


@dataclass(frozen=True, eq=False)
class Estimate:
    """A pose the tracker solved, and the frame it belongs to."""

    frame: int
    r_cam_obj: np.ndarray
    t_cam: np.ndarray


class MotionModel:
    """A constant-velocity prediction whose velocity is smoothed over the tracker's estimates.

    Each new estimate at frame f after one at frame p gives a measured per-frame motion: the
    rotation vector of dr = R_f R_p^T divided by n = f - p, and the translation (t_f - dr t_p) / n
    (both in the camera frame). The velocity is the exponential average of these measurements,
    ``v <- s * v_measured + (1 - s) * v`` with ``s`` = :attr:`TrackerConfig.velocity_smoothing`
    (an alpha-beta filter's beta): ``s = 1`` is the plain constant-velocity model of the last two
    estimates, which doubles their noise in every prediction; ``s = 0`` predicts no motion. The
    average starts from rest. The prediction k frames after the last estimate turns it by k
    times the rotation velocity and moves it by k times the translation velocity; lost frames
    are coasted over by frame index.
    """

    def __init__(self, smoothing: float):
        self.smoothing = smoothing
        self.last: Estimate | None = None
        self.rotation_per_frame = np.zeros(3)  # rotation vector (rad), camera frame
        self.translation_per_frame = np.zeros(3)  # metres, camera frame

    def update(self, estimate: Estimate) -> None:
        """Take a solved pose (later than the previous one)."""
        if self.last is not None:
            n = estimate.frame - self.last.frame
            dr = estimate.r_cam_obj @ self.last.r_cam_obj.T
            rotation = Rotation.from_matrix(dr).as_rotvec() / n
            translation = (estimate.t_cam - dr @ self.last.t_cam) / n
            s = self.smoothing  # the average starts from rest: the first noisy measurement is not taken whole
            self.rotation_per_frame = s * rotation + (1 - s) * self.rotation_per_frame
            self.translation_per_frame = s * translation + (1 - s) * self.translation_per_frame
        self.last = estimate

    def predict(self, frame: int) -> tuple[np.ndarray, np.ndarray]:
        """The pose expected at ``frame`` (the last estimate's own pose before any motion was measured)."""
        k = frame - self.last.frame
        turn = Rotation.from_rotvec(k * self.rotation_per_frame).as_matrix()
        return turn @ self.last.r_cam_obj, turn @ self.last.t_cam + k * self.translation_per_frame


def roll_tilt_hypotheses(r_cam_obj: np.ndarray, t_cam: np.ndarray, rolls: int, tilt_deg: float) -> list[np.ndarray]:
    """Attitudes around a predicted one: ``rolls`` turns about the line of sight to the target (the axis a
    lost tracker knows least), each also tilted by 0 and +-``tilt_deg`` about the camera's x and y axes."""
    sight = t_cam / np.linalg.norm(t_cam)
    tilts = [np.eye(3)]
    if tilt_deg > 0:
        tilts += [rotation_about_axis(axis, sign * np.radians(tilt_deg)) for axis in np.eye(3)[:2] for sign in (-1, 1)]
    return [tilt @ rotation_about_axis(sight, 2 * np.pi * i / rolls) @ r_cam_obj for i in range(rolls) for tilt in tilts]


class Tracker:
    """Frame-to-frame tracking of one key-feature model with a constant-velocity prediction.

    The tracker never sees the truth: :meth:`start` gives it a prior pose (frame 0's perturbed
    truth, as the seed initialised its tracker), and :meth:`step` works from the image and
    what it has estimated itself. The motion model's history holds solved poses only, never a
    prior, so an initialisation error is not extrapolated as motion. When the prediction
    fails, the tracker re-acquires around it (:meth:`reacquire`); a frame that fails both is
    lost, and the next one is predicted by coasting on the motion model.
    """

    def __init__(self, model: KeyFeatureModel, camera: PinholeCamera, visibility: Visibility,
                 config: TrackerConfig = TrackerConfig(), features: FeatureConfig = FeatureConfig(),
                 appearance: AppearanceCheck | None = None):
        self.model, self.camera, self.visibility, self.appearance = model, camera, visibility, appearance
        self.config, self.features = config, features
        self.motion = MotionModel(config.velocity_smoothing)  # holds solved poses only
        self.prior: tuple[np.ndarray, np.ndarray] | None = None
        self.frame = 0  # the index of the next frame
        self.searching = True  # the next frame's features come from the whole frame (start, or after a lost frame)
        self.held = 0  # consecutive frames tracked from the prediction (not re-acquired, not lost)

    def start(self, r_cam_obj: np.ndarray, t_cam: np.ndarray) -> None:
        """Begin (or begin again) from a prior pose of the next frame, with no motion history."""
        self.prior, self.motion = (r_cam_obj, t_cam), MotionModel(self.config.velocity_smoothing)
        self.searching, self.held = True, 0

    def predict(self) -> tuple[np.ndarray, np.ndarray]:
        """The pose expected at the next frame: the motion model's, or the prior before any estimate."""
        if self.motion.last is None:
            require(self.prior is not None, "tracker: call start(prior) before the first frame")
            return self.prior
        return self.motion.predict(self.frame)

    def region(self, r_pred: np.ndarray, t_pred: np.ndarray) -> Roi | None:
        """The predicted target's pixel box (the model's projections), grown by ``roi_margin`` of its size and the
        re-acquisition gate on every side, clipped to the frame; None for the whole frame."""
        c = self.config
        if c.roi_margin is None or self.searching:
            return None
        uv, depth = project(self.camera, self.model.points, r_pred, t_pred)
        uv = uv[depth > 0]
        if not len(uv):
            return None
        low, high = uv.min(axis=0), uv.max(axis=0)
        grow = c.roi_margin * (high - low).max() + c.gate_px * c.reacquire_gate_factor
        size = np.array([self.camera.width, self.camera.height])
        u0, v0 = np.clip(np.floor(low - grow), 0, size).astype(int)
        u1, v1 = np.clip(np.ceil(high + grow), 0, size).astype(int)
        return None if u1 - u0 < 8 or v1 - v0 < 8 else (int(u0), int(v0), int(u1), int(v1))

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

    def refine(self, points: np.ndarray, pose: tuple[np.ndarray, np.ndarray], gate: float, times: dict):
        """``passes`` rounds of match + EPnP-RANSAC + LM from ``pose``, the gate halved after each solve;
        returns ((R, t, inliers) or None, the first round's match count)."""
        solved, first_matches = None, None
        for _ in range(self.config.passes):
            start = time.perf_counter()
            model_idx, image_idx = self.match(points, *pose, gate)
            times["matching_s"] += time.perf_counter() - start
            first_matches = len(model_idx) if first_matches is None else first_matches
            start = time.perf_counter()
            attempt = None
            if len(model_idx) >= self.config.min_matches:
                attempt = solve_pose(self.model.points[model_idx], points[image_idx], self.camera, self.config)
            times["pnp_s"] += time.perf_counter() - start
            if attempt is None:
                break
            solved, pose, gate = attempt, attempt[:2], gate / 2
        return solved, first_matches or 0

    def plausible(self, r: np.ndarray, t: np.ndarray, r_ref: np.ndarray, t_ref: np.ndarray, scale: float = 1.0) -> bool:
        """Whether a solution is motion from ``(r_ref, t_ref)`` rather than a wrong local minimum."""
        jump = np.degrees(np.arccos(np.clip((np.trace(r @ r_ref.T) - 1) / 2, -1, 1)))
        return (jump <= scale * self.config.max_jump_deg
                and np.linalg.norm(t - t_ref) <= scale * self.config.max_jump_fraction * np.linalg.norm(t_ref))

    def reacquire(self, points: np.ndarray, r_pred: np.ndarray, t_pred: np.ndarray, times: dict, view=None):
        """After a failed prediction: the best solution over hypotheses about the prediction, with the gate widened
        (:class:`TrackerConfig`), nearest first. The tilts about the prediction itself are tried first, and the
        other roll angles about the line of sight only if none of them gives an accepted solution: a
        near-symmetric target gives turned solutions with as many inliers, and a track that was right a frame ago
        is more likely near its prediction than half a turn away. A solution must lie within the jump limits of
        its own hypothesis; within a ring, the best render-and-compare score wins where there is a check
        (``view``: :meth:`view`; then :meth:`verify`'d), else the most inliers. Returns ((R, t, inliers), score)
        or None."""
        c = self.config
        hypotheses = roll_tilt_hypotheses(r_pred, t_pred, c.reacquire_rolls, c.reacquire_tilt_deg)
        per_roll = len(hypotheses) // c.reacquire_rolls  # roll 0 (the prediction's own) comes first
        for ring in (hypotheses[:per_roll], hypotheses[per_roll:]):
            found = []
            for r_hyp in ring:
                solved, _ = self.refine(points, (r_hyp, t_pred), c.gate_px * c.reacquire_gate_factor, times)
                if solved is not None and self.plausible(*solved[:2], r_hyp, t_pred, c.reacquire_gate_factor):
                    found.append(solved)
            if not found:
                continue
            if view is None:
                return found[int(np.argmax([x[2] for x in found]))], float("nan")
            solved, score = self.verify(view, found[int(np.argmax(self.score(view, found, times)))], times)
            if self.accepts(score):
                return solved, score
        return None

    def view(self, image: np.ndarray, sun_cam: np.ndarray | None, times: dict, range_m: float):
        """The frame prepared for the render-and-compare check of a target near ``range_m``, and the sun (None: no
        check)."""
        if self.appearance is None or self.config.min_appearance is None or sun_cam is None:
            return None
        start = time.perf_counter()
        frame = self.appearance.frame(image, range_m)
        times["appearance_s"] += time.perf_counter() - start
        return frame, sun_cam

    def score(self, view, solutions: list, times: dict) -> np.ndarray:
        """Render-and-compare scores of solutions ((R, t, inliers)) in one batch (NaN each: no check)."""
        if view is None:
            return np.full(len(solutions), np.nan)
        start = time.perf_counter()
        scores = self.appearance.scores(view[0], [s[:2] for s in solutions], view[1])
        times["appearance_s"] += time.perf_counter() - start
        return scores

    def verify(self, view, solved, times: dict) -> tuple[tuple, float]:
        """A solution checked against the frame: its range refined (:meth:`refine_range`, with ``range_search``)
        and its render-and-compare score; ``(solved, NaN)`` with no check."""
        if view is None:
            return solved, float("nan")
        if self.config.range_search is not None:
            return self.refine_range(view, solved, times)
        return solved, float(self.score(view, [solved], times)[0])

    def refine_range(self, view, solved, times: dict) -> tuple[tuple, float]:
        """The solution moved along its line of sight to the range whose render matches the frame best.

        PnP on a target a few hundred pixels wide fixes the bearing and attitude well and the range
        least (its error is a scale of the projected points). The target is rendered at t (1 + k d),
        k = -n..n, d = ``range_search`` / n, in one batch, and the best NCC's range is refined by a
        parabola through it and its neighbours. Returns ((R, t, inliers), score).
        """
        r, t, inliers = solved
        c = self.config
        factors = 1.0 + (c.range_search / c.range_steps) * np.arange(-c.range_steps, c.range_steps + 1)
        scores = self.score(view, [(r, t * f) for f in factors], times)
        k = int(np.argmax(scores))
        factor = factors[k]
        if 0 < k < len(factors) - 1:
            left, centre, right = scores[k - 1:k + 2]
            curvature = left - 2 * centre + right
            if curvature < 0:
                factor += 0.5 * (left - right) / curvature * (factors[1] - factors[0])
        return (r, t * factor, inliers), float(scores[k])

    def accepts(self, score: float) -> bool:
        """Whether a solution passes the render-and-compare check (always, with no check)."""
        return bool(score >= self.config.min_appearance) if np.isfinite(score) else True

    def filtered(self, r: np.ndarray, t: np.ndarray, r_pred: np.ndarray, t_pred: np.ndarray):
        """The prediction moved ``pose_smoothing`` (alpha) of the way to the solution: R = exp(alpha log(R_s R_p^T)) R_p,
        t = t_p + alpha (t_s - t_p), camera frame; the alpha of an alpha-beta filter (Kalata, "The tracking index",
        IEEE TAES 20(2), 1984), whose beta is the motion model's velocity smoothing times alpha (:class:`MotionModel`).
        Applied only while the track holds (the previous frame too was tracked from its prediction): the first
        frame after a start, a re-acquisition or a lost frame, and a re-acquired frame, are taken as solved, since
        their predictions come from a prior or a pose that had just failed."""
        alpha = self.config.pose_smoothing
        if alpha == 1:
            return r, t
        turn = Rotation.from_rotvec(alpha * Rotation.from_matrix(r @ r_pred.T).as_rotvec()).as_matrix()
        return turn @ r_pred, t_pred + alpha * (t - t_pred)

    def step(self, image: np.ndarray, sun_cam: np.ndarray | None = None) -> FrameResult:
        """Track the next frame from the image alone (and the tracker's own history); ``sun_cam`` (unit vector
        toward the sun, camera frame) enables the render-and-compare check."""
        times = {"matching_s": 0.0, "pnp_s": 0.0, "reacquire_s": 0.0, "appearance_s": 0.0}
        r_pred, t_pred = self.predict()
        start = time.perf_counter()
        points = image_points(image, self.features, self.region(r_pred, t_pred))
        times["features_s"] = time.perf_counter() - start
        view = self.view(image, sun_cam, times, float(np.linalg.norm(t_pred)))
        solved, matches = self.refine(points, (r_pred, t_pred), self.config.gate_px, times)
        if solved is not None and not self.plausible(*solved[:2], r_pred, t_pred):
            solved = None
        score = float("nan")
        if solved is not None:
            solved, score = self.verify(view, solved, times)
        reacquired = False
        if solved is None or not self.accepts(score):
            start = time.perf_counter()
            found = self.reacquire(points, r_pred, t_pred, times, view)
            times["reacquire_s"] = time.perf_counter() - start
            solved, score = found if found is not None else (None, float("nan"))
            reacquired = solved is not None
        frame, self.frame = self.frame, self.frame + 1
        self.searching = solved is None
        if solved is None:
            self.held = 0
            return FrameResult(None, None, matches, 0, True, False, times)
        r, t, inliers = solved
        if reacquired and not self.plausible(r, t, r_pred, t_pred):
            self.motion = MotionModel(self.config.velocity_smoothing)  # a jump is a new start, not motion
        elif not reacquired and self.held:
            r, t = self.filtered(r, t, r_pred, t_pred)
        self.held = 0 if reacquired else self.held + 1
        self.motion.update(Estimate(frame, r, t))
        return FrameResult(r, t, matches, inliers, False, reacquired, times, score)
