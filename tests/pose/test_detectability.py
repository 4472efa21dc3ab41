"""Detectability of key-feature model points: the synthetic views, the rates on a rendered target, the pruning."""

import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.pose.detectability import DetectabilityConfig, Detections, detectable_model, detections, synthetic_views
from prlearn.pose.features import FeatureConfig
from prlearn.pose.keyfeatures import KeyFeatureModel
from prlearn.pose.scenario import FRAME_SENSOR
from prlearn.pose.target import HEX_RADIUS


def test_synthetic_views_keep_their_ranges_and_phase_angles_and_repeat_by_seed():
    config = DetectabilityConfig(views=200, max_phase_deg=60.0, seed=3)
    views = synthetic_views(config, (4.0, 10.0))
    np.testing.assert_allclose(views.pos_cam[:, :2], 0.0)  # on the optical axis
    assert views.pos_cam[:, 2].min() >= 4.0 and views.pos_cam[:, 2].max() <= 10.0
    phase = np.degrees(np.arccos(-views.sun_cam[:, 2]))  # toward the camera is -z
    assert phase.max() <= 60.0 + 1e-9 and phase.max() > 50.0
    np.testing.assert_allclose(np.linalg.norm(views.sun_cam, axis=1), 1.0)
    np.testing.assert_allclose(synthetic_views(config, (4.0, 10.0)).r_cam_obj, views.r_cam_obj)
    assert not np.allclose(synthetic_views(DetectabilityConfig(views=200, seed=4), (4.0, 10.0)).r_cam_obj,
                           views.r_cam_obj)
    with pytest.raises(PrlearnError, match="near <= far"):
        synthetic_views(config, (10.0, 4.0))


def test_corners_are_detected_far_more_often_than_the_middle_of_flat_sides(small_scene):
    target, manual, camera, visibility, _, variant = small_scene
    sides = np.radians(30.0 + 60.0 * np.arange(6))  # the centres of the hexagon's six flat sides, mid-length
    flat = np.stack([HEX_RADIUS * np.cos(np.pi / 6) * np.cos(sides), HEX_RADIUS * np.cos(np.pi / 6) * np.sin(sides),
                     np.zeros(6)], axis=1)
    corners = manual.points[:12]  # the hexagon's corners, front and back
    points = np.vstack([corners, flat])
    found = detections(points, target, camera, visibility, FRAME_SENSOR, FeatureConfig(),
                       DetectabilityConfig(views=24), (4.0, 6.0), 12.0, 2, variant)
    rates = found.rates
    assert found.seen.shape == (24, 18) and (found.seen.sum(axis=0) > 0).all()
    assert not (found.found & ~found.seen).any()  # found only where seen
    assert np.median(rates[:12]) >= 0.3
    assert rates[12:].max() <= 0.05  # measured: 0 on every side, 0.28-0.56 at the corners
    moved = np.linalg.norm(found.where_found(points)[:12] - corners, axis=1)  # where the detector fires: the corners
    assert moved.max() < 0.02  # measured: 3-12 mm (a pixel is 7-11 mm at 4-6 m here)
    kept = detectable_model(KeyFeatureModel("test", points), rates, 0.3)
    assert len(kept.points) >= 8 and not np.isin(flat, kept.points).all(axis=1).any()


def test_pruning_to_fewer_than_four_points_is_a_one_line_error():
    model = KeyFeatureModel("h", np.eye(5, 3))
    with pytest.raises(PrlearnError, match="^detectability.min_rate: only 2 of the 5 points") as info:
        detectable_model(model, np.array([0.9, 0.8, 0.1, np.nan, 0.0]), 0.5)
    assert "\n" not in str(info.value)
    assert len(detectable_model(model, np.array([0.9, 0.8, 0.7, np.nan, 0.6]), 0.5).points) == 4
    with pytest.raises(PrlearnError, match="detectability.min_rate"):
        DetectabilityConfig(min_rate=0.0)


def test_the_detection_radius_follows_the_tracker_gate_unless_given():
    assert DetectabilityConfig().radius(12.0) == 2.0 and DetectabilityConfig().radius(24.0) == 4.0
    assert DetectabilityConfig(radius_px=3.0).radius(24.0) == 3.0


def test_rates_and_points_found_per_view_from_the_views_detections():
    seen = np.array([[1, 1, 0], [1, 1, 0], [1, 0, 0], [1, 1, 0]], dtype=bool)
    found = np.array([[1, 0, 0], [1, 1, 0], [0, 0, 0], [1, 0, 0]], dtype=bool)
    hits = np.full((4, 3, 3), np.nan)
    hits[found] = np.arange(12.0).reshape(4, 3)[: found.sum()]
    d = Detections(seen, found, hits)
    np.testing.assert_allclose(d.rates, [0.75, 1 / 3, np.nan])
    np.testing.assert_array_equal(d.found_per_view(np.array([True, True, False])), [1, 2, 0, 1])
    np.testing.assert_array_equal(d.found_per_view(np.array([False, True, False])), [0, 1, 0, 0])
    points = np.full((3, 3), -1.0)
    moved = d.where_found(points)  # point 0 found in views 0, 1, 3 (hits rows 0, 1, 3); point 1 in view 1 (row 2)
    np.testing.assert_allclose(moved, [np.median([[0, 1, 2], [3, 4, 5], [9, 10, 11]], axis=0), [6, 7, 8], [-1, -1, -1]])


def test_the_reduced_model_keeps_the_detectable_points_moved_where_they_are_found_unless_told_not_to():
    from prlearn.pose.detectability import reduced_model

    points = np.arange(15.0).reshape(5, 3)
    seen = np.ones((2, 5), dtype=bool)
    found = np.array([[1, 1, 1, 1, 0], [1, 1, 1, 1, 0]], dtype=bool)
    hits = np.where(found[..., None], points[None] + 0.5, np.nan)
    d = Detections(seen, found, hits)
    model = KeyFeatureModel("h", points)
    np.testing.assert_allclose(reduced_model(model, d, DetectabilityConfig(min_found=4))[0].points, points[:4] + 0.5)
    np.testing.assert_allclose(reduced_model(model, d, DetectabilityConfig(relocate=False, min_found=4))[0].points, points[:4])


def test_the_rate_is_lowered_where_it_would_leave_the_median_view_too_few_points_to_match():
    from prlearn.pose.detectability import chosen_rate

    seen = np.ones((4, 9), dtype=bool)
    found = np.zeros((4, 9), dtype=bool)
    found[:, :3] = True  # three points found in every view ...
    for view, points in enumerate(([3, 4], [5, 6], [7], [8])):
        found[view, points] = True  # ... six in one view each (rate 0.25)
    d = Detections(seen, found, np.full((4, 9, 3), np.nan))
    assert chosen_rate(d, 0.3, min_found=3) == 0.3  # three a view are enough
    assert chosen_rate(d, 0.3, min_found=4) == 0.25  # four need the points found once too
    assert chosen_rate(d, 0.3, min_found=8) == 0.0  # the whole model's median view finds 4.5: nothing is dropped
    found[:, 8] = False  # point 8 never found: dropped whenever the rates are acted on
    assert chosen_rate(Detections(seen, found, np.full((4, 9, 3), np.nan)), 0.3, min_found=4) == 0.25
