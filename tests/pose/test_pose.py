"""Pose tracking: scenarios, target and models, features' (u, v) order, EPnP + LM, lost frames, the script."""

import csv
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.pose.features import image_points
from prlearn.pose.keyfeatures import KeyFeatureModel, manual_model
from prlearn.pose.scenario import CameraConfig, ScenarioConfig, ground_truth, range_span
from prlearn.pose.target import deos_like_target
from prlearn.pose.tracker import TrackerConfig, project, solve_pose
from prlearn.tasks.pose import run_pose
from tests.composed import composed

ROOT = Path(__file__).resolve().parents[2]


def test_camera_is_the_seeds_wfov_at_any_render_width():
    for width in (2048, 512):
        cam = CameraConfig(render_width=width).camera()
        assert np.degrees(2 * np.arctan(1024 * 5.5e-6 / 12.5e-3)) == pytest.approx(np.degrees(cam.fov_x_rad))
    assert np.degrees(CameraConfig().camera().fov_x_rad) == pytest.approx(48.5, abs=1.5)  # the seed's "47 x 47"


def test_scenarios_follow_the_seeds_motions():
    approach = ground_truth(ScenarioConfig("approach", frame_rate_hz=1.0))
    ranges = np.linalg.norm(approach.t_cam, axis=1)
    assert ranges[0] == pytest.approx(10.0) and ranges[-1] == pytest.approx(4.0) and len(ranges) == 301
    np.testing.assert_allclose(np.diff(ranges), -0.02)
    fly = ScenarioConfig("flyaround", frame_rate_hz=1.0)
    _, azimuth = fly.range_and_azimuth(fly.times())
    assert (azimuth[0], azimuth.min(), azimuth[-1]) == pytest.approx((86.0, 50.0, 77.0))
    assert range_span([ScenarioConfig("approach"), fly]) == pytest.approx((4.0, 10.0))
    truth = ground_truth(fly)
    np.testing.assert_allclose(np.linalg.norm(truth.t_cam, axis=1), 5.9)
    np.testing.assert_allclose(truth.t_cam[:, :2], 0.0, atol=1e-12)  # the camera looks at the target
    for r in truth.r_cam_obj[::20]:
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    step = approach.r_cam_obj[10] @ approach.r_cam_obj[9].T  # camera direction fixed: only the 1 deg/s spin
    assert np.degrees(np.arccos((np.trace(step) - 1) / 2)) == pytest.approx(1.0)


def test_target_and_manual_model():
    target, geometry = deos_like_target()
    assert 30_000 < len(target.mesh.vertices) < 80_000
    assert set(target.material_names) >= {"mli_foil", "solar_cell"}
    assert len(manual_model(geometry).points) == 35
    with pytest.raises(PrlearnError, match=">= 4 points"):
        KeyFeatureModel("tiny", np.zeros((3, 3)))


def test_key_feature_models_round_trip(tmp_path):
    model = KeyFeatureModel("m", np.random.default_rng(0).normal(size=(10, 3)))
    for suffix in (".csv", ".ply"):
        back = KeyFeatureModel.load(model.save(tmp_path / f"m{suffix}"))
        np.testing.assert_allclose(back.points, model.points)


def test_features_are_u_v_not_row_col():
    image = np.full((80, 120), 100.0)
    image[20:40, 60:100] = 1000.0  # rows 20-39, columns 60-99
    points = image_points(image)
    corners = np.array([[60, 20], [99, 20], [60, 39], [99, 39]], dtype=float)  # (u, v)
    distance = np.linalg.norm(points[:, None] - corners[None], axis=2).min(axis=0)
    assert np.all(distance < 2.5)


def test_features_of_a_region_of_interest_are_the_whole_frames_there_in_frame_pixels():
    image = np.full((200, 300), 100.0)
    image[20:40, 60:100] = 1000.0  # a bright box inside the region of interest ...
    image[150:180, 220:260] = 3000.0  # ... and a brighter one outside it, which sets the frame's scale
    roi = (40, 5, 130, 60)
    inside = image_points(image, roi=roi)
    whole = image_points(image)
    corners = np.array([[60, 20], [99, 20], [60, 39], [99, 39]], dtype=float)
    assert np.all(np.linalg.norm(inside[:, None] - corners[None], axis=2).min(axis=0) < 2.5)  # frame pixels
    assert np.all((inside >= [40, 5]) & (inside < [130, 60]))
    whole_in_roi = whole[(whole[:, 0] >= 45) & (whole[:, 0] < 125) & (whole[:, 1] >= 10) & (whole[:, 1] < 55)]
    # the same corners; Hough's end points move along their edges a little (its random sampling sees other pixels)
    assert np.linalg.norm(whole_in_roi[:, None] - inside[None], axis=2).min(axis=1).max() < 3.0


def test_the_motion_model_smooths_the_velocity_and_at_one_is_the_last_two_estimates():
    from scipy.spatial.transform import Rotation

    from prlearn.pose.tracker import Estimate, MotionModel

    turn = Rotation.from_rotvec([0.0, 0.01, 0.0]).as_matrix()  # 0.57 deg a frame about the camera's y axis
    poses = [(np.linalg.matrix_power(turn, k), np.array([0.0, 0.0, 10.0 - 0.02 * k])) for k in range(4)]
    plain = MotionModel(1.0)
    for k in (0, 2):  # a lost frame between them: the motion is spread over two frames
        plain.update(Estimate(k, *poses[k]))
    r, t = plain.predict(3)
    np.testing.assert_allclose(r, poses[3][0], atol=1e-12)
    np.testing.assert_allclose(t, turn @ poses[2][1] + (poses[2][1] - turn @ turn @ poses[0][1]) / 2, atol=1e-12)
    still = MotionModel(0.0)
    for k in (0, 1):
        still.update(Estimate(k, *poses[k]))
    np.testing.assert_array_equal(still.predict(2)[1], poses[1][1])  # no motion is taken

    rng = np.random.default_rng(0)  # a target at rest seen through 2 cm of noise: the plain model doubles it
    errors = {}
    for smoothing in (1.0, TrackerConfig().velocity_smoothing):
        model, miss = MotionModel(smoothing), []
        for k in range(200):
            t_meas = np.array([0.0, 0.0, 10.0]) + rng.normal(0, 0.02, 3)
            if model.last is not None:
                miss.append(np.linalg.norm(model.predict(k)[1] - [0.0, 0.0, 10.0]))
            model.update(Estimate(k, np.eye(3), t_meas))
        errors[smoothing] = np.median(miss)
    assert errors[TrackerConfig().velocity_smoothing] < 0.6 * errors[1.0]


def test_epnp_with_lm_refinement_recovers_a_pose_despite_outliers():
    rng = np.random.default_rng(1)
    camera = CameraConfig(render_width=1024).camera()
    points = rng.uniform(-0.5, 0.5, size=(30, 3))
    r_true = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    r_true *= np.linalg.det(r_true)
    t_true = np.array([0.1, -0.05, 6.0])
    uv, _ = project(camera, points, r_true, t_true)
    uv += rng.normal(0, 0.3, uv.shape)
    uv[:6] += rng.uniform(20, 60, size=(6, 2))  # six gross outliers
    r, t, inliers = solve_pose(points, uv, camera, TrackerConfig())
    assert inliers >= 22
    assert np.linalg.norm(t - t_true) < 0.01 * 6.0
    assert np.degrees(np.arccos(np.clip((np.trace(r @ r_true.T) - 1) / 2, -1, 1))) < 0.5


def test_too_few_points_is_no_pose_not_an_exception():
    camera = CameraConfig(render_width=256).camera()
    assert solve_pose(np.zeros((4, 3)) + np.eye(4, 3), np.full((4, 2), 100.0), camera, TrackerConfig()) is None


@pytest.fixture(scope="module")
def approach_frames(small_scene, tmp_path_factory):
    from prlearn.files import read_png
    from prlearn.pose.scenario import render_sequence

    target, _, camera, _, truth, variant = small_scene
    folder = tmp_path_factory.mktemp("approach")
    rows = render_sequence(target, camera, truth, folder, 2, variant, progress=False)
    return [read_png(folder / r["file"]) for r in rows]


@pytest.fixture(scope="module")
def appearance(small_scene):
    from prlearn.pose.appearance import AppearanceCheck

    target, _, camera, _, _, variant = small_scene
    return AppearanceCheck(target, camera, variant)


def _angle(r_a, r_b) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(r_a @ r_b.T) - 1) / 2, -1, 1))))


def test_a_frame_without_the_target_is_lost_and_nothing_is_fabricated(small_scene):
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    tracker = Tracker(model, camera, visibility)
    tracker.start(truth.r_cam_obj[0], truth.t_cam[0])
    blank = np.full((camera.height, camera.width), 100, dtype=np.uint16)
    for _ in range(2):
        result = tracker.step(blank)
        assert result.lost and result.r_cam_obj is None and result.t_cam is None and not result.reacquired
    assert tracker.motion.last is None  # a lost frame adds nothing to the motion model
    assert tracker.region(truth.r_cam_obj[0], truth.t_cam[0]) is None  # and the next searches the whole frame


def test_a_tracked_frame_looks_for_features_around_the_predicted_target_only(small_scene, approach_frames):
    from prlearn.pose.tracker import Tracker, project

    _, model, camera, visibility, truth, _ = small_scene
    tracker = Tracker(model, camera, visibility)
    tracker.start(truth.r_cam_obj[0], truth.t_cam[0])
    assert tracker.region(*tracker.predict()) is None  # the first frame: the whole frame
    assert not tracker.step(approach_frames[0]).lost
    u0, v0, u1, v1 = tracker.region(*tracker.predict())
    uv, _ = project(camera, model.points, truth.r_cam_obj[1], truth.t_cam[1])
    assert (uv.min(axis=0) >= [u0, v0]).all() and (uv.max(axis=0) < [u1, v1]).all()
    assert (u1 - u0) * (v1 - v0) < 0.6 * camera.width * camera.height  # the target fills a third of this frame
    whole = Tracker(model, camera, visibility, TrackerConfig(roi_margin=None))
    whole.start(truth.r_cam_obj[0], truth.t_cam[0])
    whole.step(approach_frames[0])
    assert whole.region(*whole.predict()) is None


def test_the_prior_never_counts_as_motion(small_scene, approach_frames):
    """After start(prior) and one solved frame, the next prediction is that frame's pose: the prior's error is
    not extrapolated (the old history held the prior as if it were the previous frame's estimate)."""
    from prlearn.pose.tracker import Tracker, perturbed

    _, model, camera, visibility, truth, _ = small_scene
    tracker = Tracker(model, camera, visibility)
    prior = perturbed(truth.r_cam_obj[0], truth.t_cam[0], TrackerConfig(init_rotation_deg=4.0), np.random.default_rng(3))
    tracker.start(*prior)
    first = tracker.step(approach_frames[0])
    assert not first.lost
    r_pred, t_pred = tracker.predict()
    np.testing.assert_array_equal(r_pred, first.r_cam_obj)
    np.testing.assert_array_equal(t_pred, first.t_cam)


def test_truth_free_tracking_of_a_short_approach_stays_accurate(small_scene, approach_frames, appearance):
    from prlearn.pose.tracker import Tracker, perturbed

    _, model, camera, visibility, truth, _ = small_scene
    tracker = Tracker(model, camera, visibility, appearance=appearance)
    tracker.start(*perturbed(truth.r_cam_obj[0], truth.t_cam[0], TrackerConfig(), np.random.default_rng(0)))
    results = [tracker.step(image, sun) for image, sun in zip(approach_frames, truth.sun_cam)]
    scores = [r.appearance for r in results if not r.lost]
    assert np.median(scores) > 0.95 and min(scores) >= TrackerConfig().min_appearance  # estimates render like frames
    tracked = [k for k, r in enumerate(results) if not r.lost]
    assert len(tracked) >= len(results) - 1
    angles = [_angle(results[k].r_cam_obj, truth.r_cam_obj[k]) for k in tracked]
    ranges = [abs(np.linalg.norm(results[k].t_cam) - np.linalg.norm(truth.t_cam[k])) / np.linalg.norm(truth.t_cam[k])
              for k in tracked]
    # measured 0.9 deg and 0.45 % with the range refined by render-and-compare (1.4 % without: 512 px is 4 x coarser
    # than the seed's camera, and 1 % of range is 2 px of disparity here)
    assert np.median(angles) < 2.0 and np.median(ranges) < 0.01


def test_reacquisition_recovers_from_a_corrupted_pose_within_a_few_frames(small_scene, approach_frames):
    """Started 12 deg off about the line of sight (about 20 px at the rim, beyond the 12 px gate, so the
    prediction alone finds nothing), re-acquisition, not the truth, brings the track back within 2 frames."""
    from prlearn.geometry.rotations import rotation_about_axis
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    sight = truth.t_cam[0] / np.linalg.norm(truth.t_cam[0])
    corrupted = (rotation_about_axis(sight, np.radians(12.0)) @ truth.r_cam_obj[0], truth.t_cam[0] * 1.02)
    alone = Tracker(model, camera, visibility, TrackerConfig(reacquire_rolls=1, reacquire_tilt_deg=0.0,
                                                             reacquire_gate_factor=1.0))
    alone.start(*corrupted)
    first_alone = alone.step(approach_frames[0])  # the prediction alone: lost, or wrong
    assert first_alone.lost or _angle(first_alone.r_cam_obj, truth.r_cam_obj[0]) > 3.0
    tracker = Tracker(model, camera, visibility)
    tracker.start(*corrupted)
    results = [tracker.step(image) for image in approach_frames[:6]]
    assert results[0].reacquired
    assert all(not r.lost and _angle(r.r_cam_obj, truth.r_cam_obj[k]) < 3.0 for k, r in enumerate(results) if k >= 1)


def _pose_script(tmp_path, *overrides):
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    variant = os.environ.get("PRLEARN_TEST_VARIANT")
    args = ["camera.render_width=256", "scenario.duration_s=3", "scenario.frame_rate_hz=1", "models=[manual,harris3d]",
            "tracker.gate_px=6", "detectability.radius_px=2", "render.spp=2", "progress=false", f"hydra.run.dir={tmp_path}/run",
            *([f"render.variant={variant}"] if variant else []), *overrides]
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "pose.py"), *args], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=600)


def test_pose_script_runs_both_tests_end_to_end(tmp_path):
    result = _pose_script(tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    run = tmp_path / "run"
    rows = list(csv.DictReader((run / "summary.csv").open()))
    assert {(r["model"], r["test"]) for r in rows} == {(m, t) for m in ("manual", "harris3d")
                                                       for t in ("approach", "flyaround", "total")}
    for r in rows:
        assert int(r["frames"]) == (8 if r["test"] == "total" else 4)
        assert int(r["truth_resets"]) == 0  # the truth is used for frame 0's prior only
    # accuracy is tested on a sequence at a resolution where it means something (test_truth_free_tracking_...)
    frames = list(csv.DictReader((run / "frames.csv").open()))
    assert all(r["angle_deg"] == "nan" for r in frames if r["lost"] == "True")  # no fabricated pose
    assert (run / "approach" / "poses.csv").is_file() and len(list((run / "flyaround" / "frames").glob("*.png"))) == 4
    for name in ("summary.md", "errors_manual_approach.png", "errors_harris3d_flyaround.png", "model_manual.csv"):
        assert (run / name).stat().st_size > 50
    assert "| model |" in result.stdout and "PnP" in result.stdout
    kept, total = map(int, re.search(r"harris3d keeps (\d+) of (\d+) points", result.stdout).groups())
    assert 4 <= kept < total  # detectability.models: the Harris3D points the detector finds on renders of the target
    assert sum(1 for _ in (run / "model_harris3d.csv").open()) - 1 == kept


def test_pose_bad_config_is_one_line(tmp_path):
    with pytest.raises(PrlearnError, match="^tests: "):
        run_pose(composed("pose", "tests=[docking]"), tmp_path)
    with pytest.raises(PrlearnError, match="sift") as info:
        run_pose(composed("pose", "models=[sift]", "tests=[approach]", "camera.render_width=256"), tmp_path)
    assert "\n" not in str(info.value)
    with pytest.raises(PrlearnError, match=r"^detectability.models: \['harris3D'\] are not key-feature models"):
        run_pose(composed("pose", "detectability.models=[harris3D]", "tests=[approach]", "camera.render_width=256"),
                 tmp_path)
    with pytest.raises(PrlearnError, match="^appearance.spp: must be >= 1"):
        run_pose(composed("pose", "appearance.spp=0", "tests=[approach]", "camera.render_width=256"), tmp_path)


def _stub_tracker(small_scene, solutions):
    """A tracker whose match + PnP rounds return ``solutions(hypothesis rotation)``: the rules around them alone."""
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    tracker = Tracker(model, camera, visibility)
    tracker.refine = lambda points, pose, gate, times: (solutions(*pose), 20)
    return tracker, truth


def test_reacquisition_takes_a_solution_near_the_prediction_before_a_turned_one_with_more_inliers(small_scene):
    from prlearn.geometry.rotations import rotation_about_axis

    r0 = np.eye(3)
    t0 = np.array([0.0, 0.0, 5.0])
    tracker, _ = _stub_tracker(small_scene, lambda r, t: (r, t, 30 if _angle(r, r0) > 90 else 10))
    (r, t, inliers), _ = tracker.reacquire(np.zeros((0, 2)), r0, t0, {"matching_s": 0.0, "pnp_s": 0.0})
    assert _angle(r, r0) < 10 and inliers == 10  # not the half-turned solution with 30 inliers
    tracker, _ = _stub_tracker(small_scene, lambda r, t: (r, t, int(_angle(r, r0))) if _angle(r, r0) > 90 else None)
    (r, _, _), _ = tracker.reacquire(np.zeros((0, 2)), r0, t0, {"matching_s": 0.0, "pnp_s": 0.0})
    assert _angle(r, rotation_about_axis(t0, np.pi) @ r0) < 10  # the other rolls when nothing is near


def test_a_reacquired_jump_restarts_the_motion_model_at_rest(small_scene):
    from prlearn.geometry.rotations import rotation_about_axis
    from prlearn.pose.tracker import Estimate

    flipped = rotation_about_axis(np.array([0.0, 0.0, 1.0]), np.pi)
    tracker, truth = _stub_tracker(small_scene, lambda r, t: None)  # the prediction finds nothing ...
    tracker.reacquire = lambda points, r, t, times, view: ((flipped @ r, t, 12), float("nan"))  # ... a turned pose
    r0, t0 = truth.r_cam_obj[0], truth.t_cam[0]
    tracker.motion.update(Estimate(0, r0, t0))
    tracker.motion.update(Estimate(1, r0, t0 + [0.0, 0.0, 0.1]))
    tracker.frame = 2
    blank = np.full((small_scene[2].height, small_scene[2].width), 100, dtype=np.uint16)
    result = tracker.step(blank)
    assert result.reacquired and not result.lost
    assert not tracker.motion.translation_per_frame.any() and not tracker.motion.rotation_per_frame.any()


def test_the_target_rendered_at_the_true_pose_matches_the_frame_best(small_scene, approach_frames, appearance):
    """Render-and-compare: the truth scores near 1, a pose turned about the line of sight clearly less."""
    from prlearn.geometry.rotations import rotation_about_axis

    *_, truth, _ = small_scene
    r, t, sun = truth.r_cam_obj[3], truth.t_cam[3], truth.sun_cam[3]
    sight = t / np.linalg.norm(t)
    turned = [(rotation_about_axis(sight, np.radians(deg)) @ r, t) for deg in (0.0, 5.0, 10.0)]
    scores = appearance.scores(appearance.frame(approach_frames[3], np.linalg.norm(t)), turned + [(r, t * 1.1)], sun)
    assert scores[0] > 0.95 and scores[0] > scores[1] + 0.03 > scores[2] + 0.06, scores
    assert scores[3] < scores[0] - 0.1, scores  # 10 % too far: the rendered target is too small
    blank = np.full_like(approach_frames[3], 100)
    assert appearance.scores(appearance.frame(blank, np.linalg.norm(t)), turned[:1], sun)[0] == 0.0  # nothing to match


def test_reacquisition_with_the_appearance_check_takes_the_pose_that_renders_like_the_frame(
        small_scene, approach_frames, appearance):
    """Every hypothesis "solves" to itself; the wrong ones have more inliers, the true one renders like the frame."""
    from prlearn.geometry.rotations import rotation_about_axis
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    r_true, t_true, sun = truth.r_cam_obj[2], truth.t_cam[2], truth.sun_cam[2]
    r_pred = rotation_about_axis(np.array([1.0, 0.0, 0.0]), np.radians(6.0)) @ r_true  # a 6 deg tilt recovers it
    times = {"matching_s": 0.0, "pnp_s": 0.0, "appearance_s": 0.0}
    for check in (None, appearance):
        tracker = Tracker(model, camera, visibility, appearance=check)
        tracker.refine = lambda points, pose, gate, times: ((*pose, 10 if _angle(pose[0], r_true) < 0.1 else 30), 20)
        view = tracker.view(approach_frames[2], sun, times, np.linalg.norm(t_true))
        (r, _, inliers), score = tracker.reacquire(np.zeros((0, 2)), r_pred, t_true, times, view)
        if check is None:
            assert inliers == 30 and _angle(r, r_true) > 5 and np.isnan(score)  # most inliers: a wrong pose
        else:
            assert inliers == 10 and _angle(r, r_true) < 0.1 and score > 0.95  # best render: the true one


def test_a_solution_that_does_not_render_like_the_frame_is_rejected(small_scene, approach_frames, appearance):
    """The prediction "solves" to a pose 30 deg off about the line of sight (the tracker started there, so no jump);
    re-acquisition finds nothing better, so the frame is lost rather than tracked wrong; without the check the wrong
    pose is taken."""
    from prlearn.geometry.rotations import rotation_about_axis
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    r_true, t_true, sun = truth.r_cam_obj[1], truth.t_cam[1], truth.sun_cam[1]
    sight = t_true / np.linalg.norm(t_true)
    wrong = rotation_about_axis(sight, np.radians(30.0)) @ r_true
    for check, lost in ((appearance, True), (None, False)):
        tracker = Tracker(model, camera, visibility, TrackerConfig(reacquire_rolls=1, reacquire_tilt_deg=0.0),
                          appearance=check)
        tracker.refine = lambda points, pose, gate, times: ((wrong, t_true, 30), 30)
        tracker.start(wrong, t_true)
        result = tracker.step(approach_frames[1], sun)
        assert result.lost == lost, result


def test_the_range_is_refined_to_the_one_that_renders_like_the_frame(small_scene, approach_frames, appearance):
    """A solution 1.5 % too far (the PnP's weak axis) is brought back along its line of sight."""
    from prlearn.pose.tracker import Tracker

    _, model, camera, visibility, truth, _ = small_scene
    r, t, sun = truth.r_cam_obj[4], truth.t_cam[4], truth.sun_cam[4]
    tracker = Tracker(model, camera, visibility, appearance=appearance)
    times = {"appearance_s": 0.0}
    view = tracker.view(approach_frames[4], sun, times, np.linalg.norm(t))
    (r_new, t_new, inliers), score = tracker.refine_range(view, (r, t * 1.015, 12), times)
    assert inliers == 12 and np.array_equal(r_new, r)
    assert abs(np.linalg.norm(t_new) / np.linalg.norm(t) - 1) < 0.004 and score > 0.95
    np.testing.assert_allclose(t_new / np.linalg.norm(t_new), t / np.linalg.norm(t), atol=1e-12)  # the same bearing
    assert times["appearance_s"] > 0


def test_the_comparison_frame_keeps_the_principal_point_and_its_ncc_ignores_gain():
    from prlearn.geometry.camera import PinholeCamera
    from prlearn.pose.appearance import block_factor, block_mean, ncc

    camera = PinholeCamera(1024, 1024)
    assert block_factor(camera, 400.0, 50.0) == 8  # the target brought to about 50 px
    assert block_factor(camera, 150.0, 50.0) == 2  # not 3: 1024 = 3 x 341 + 1 cannot be split evenly between edges
    assert block_factor(camera, 250.0, 50.0) == 5  # 1024 = 5 x 204 + 4: two pixels dropped at each edge
    assert block_factor(camera, 20.0, 50.0) == 1
    image = np.arange(100.0).reshape(10, 10)
    np.testing.assert_allclose(block_mean(image, 4), [[27.5, 31.5], [67.5, 71.5]])  # rows and columns 1-8
    rng = np.random.default_rng(0)
    a = rng.random(50)
    assert ncc(a, 3.0 * a + 7.0) == pytest.approx(1.0) and ncc(a, -a) == pytest.approx(-1.0)
    assert ncc(a, np.ones(50)) == 0.0


def test_the_summary_counts_lost_frames_outside_and_takes_medians_over_tracked_frames_only():
    from prlearn.pose.evaluation import frame_errors, summarise

    eye = np.eye(3)
    times = {"features_s": 0.0, "matching_s": 0.0, "pnp_s": 0.0, "appearance_s": 0.0, "reacquire_s": 0.0}
    rows = []
    for range_m, estimate in ((10.0, np.array([0.0, 0.05, 10.0])), (4.0, np.array([0.0, 0.0, 4.2])), (5.0, None)):
        errors = frame_errors(None if estimate is None else eye, estimate, eye, np.array([0.0, 0.0, range_m]))
        rows.append({**errors, "range_m": range_m, "lost": estimate is None, "reacquired": False,
                     "truth_reset": False, **times})
    s = summarise(rows)
    assert (s["frames"], s["lost"]) == (3, 1)
    assert s["within_1pct"] == pytest.approx(100 / 3)  # the 10 m range is right; 5 % off at 4 m, and lost, are not
    assert s["median_position_m"] == pytest.approx((0.05 + 0.2) / 2)
    assert s["median_position_pct"] == pytest.approx((0.5 + 5.0) / 2)


def test_pose_smoothing_moves_the_prediction_part_of_the_way_to_a_tracked_solution_only(small_scene):
    from dataclasses import replace

    from prlearn.geometry.rotations import rotation_about_axis
    from prlearn.pose.tracker import Estimate

    target, model, camera, visibility, truth, _ = small_scene
    r0, t0 = truth.r_cam_obj[0], truth.t_cam[0]
    turn = rotation_about_axis(np.array([0.0, 1.0, 0.0]), np.radians(4.0))
    blank = np.full((camera.height, camera.width), 100, dtype=np.uint16)
    for alpha in (1.0, 0.25):
        tracker, _ = _stub_tracker(small_scene, lambda r, t: (turn @ r, t + [0.0, 0.0, 0.08], 12))  # 4 deg, 8 cm off
        tracker.config = replace(tracker.config, pose_smoothing=alpha)
        tracker.motion.update(Estimate(0, r0, t0))
        tracker.frame, tracker.held = 1, 1  # the track holds; it predicts r0, t0 (no motion measured yet)
        result = tracker.step(blank)
        assert not result.reacquired
        assert _angle(result.r_cam_obj, r0) == pytest.approx(4.0 * alpha, abs=1e-6)
        np.testing.assert_allclose(result.t_cam - t0, [0.0, 0.0, 0.08 * alpha], atol=1e-12)
        assert tracker.motion.last.r_cam_obj is result.r_cam_obj  # the filtered pose is the track's state
    tracker, _ = _stub_tracker(small_scene, lambda r, t: (turn @ r, t, 12))
    tracker.config = replace(tracker.config, pose_smoothing=0.25)
    tracker.motion.update(Estimate(0, r0, t0))
    tracker.frame = 3  # two frames lost (the track does not hold): the solution is taken as solved ...
    assert _angle(tracker.step(blank).r_cam_obj, r0) == pytest.approx(4.0, abs=1e-6)
    assert tracker.held == 1
    r_pred, _ = tracker.predict()
    assert _angle(tracker.step(blank).r_cam_obj, r_pred) == pytest.approx(1.0, abs=1e-6)  # ... the next filtered
    with pytest.raises(PrlearnError, match="^tracker.pose_smoothing"):
        TrackerConfig(pose_smoothing=0.0)


def test_the_reduction_keeps_enough_points_a_view_and_warns_where_the_detector_offers_too_few(tmp_path, caplog):
    import logging

    caplog.set_level(logging.INFO, logger="prlearn.tasks.pose")
    base = ["camera.render_width=256", "scenario.duration_s=1", "tests=[approach]", "models=[harris3d]",
            "tracker.gate_px=6", "detectability.views=16", "render.spp=2", "progress=false"]
    run_pose(composed("pose", *base, "detectability.radius_px=2", "detectability.min_rate=0.6"), tmp_path / "a")
    kept = re.search(r"found in >= (\d+) % of the views that see them; a median (\d+) found per view",
                     caplog.text).groups()
    assert int(kept[0]) < 60 and int(kept[1]) >= 8  # 0.6 lowered until the median view finds detectability.min_found
    caplog.clear()
    run_pose(composed("pose", *base, "detectability.radius_px=0.2"), tmp_path / "b")
    assert any(r.levelname == "WARNING" and "fewer than tracker.min_matches" in r.getMessage() for r in caplog.records)
    assert re.search(r"keeps (\d+) of \1 points", caplog.text)  # too few found to act on: nothing dropped
