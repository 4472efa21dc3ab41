"""Measured COI with background, threshold and covariance; the sphere correction and bearings."""

import numpy as np
import pytest

from prlearn.coi import (
    angle_between,
    bearing,
    center_of_intensity,
    centroid_offset,
    correct,
    corrected_bearing,
)
from prlearn.errors import PrlearnError
from prlearn.geometry import PinholeCamera, projected_sun_direction


def gaussian_blob(shape=(48, 64), centre=(30.3, 20.7), sigma=2.0, peak=1000.0, background=100.0):
    v, u = np.mgrid[: shape[0], : shape[1]]
    return background + peak * np.exp(-((u - centre[0]) ** 2 + (v - centre[1]) ** 2) / (2 * sigma**2))


def test_noise_free_blob_gives_its_centre_and_the_background():
    m = center_of_intensity(gaussian_blob())
    np.testing.assert_allclose(m.uv, [30.3, 20.7], atol=1e-3)
    assert m.background == pytest.approx(100.0)
    assert m.flux == pytest.approx(1000 * 2 * np.pi * 4, rel=1e-3)


def test_covariance_predicts_the_scatter_over_noise_draws():
    rng = np.random.default_rng(3)
    clean = gaussian_blob(peak=300.0)
    draws = [center_of_intensity(clean + rng.normal(0, 5.0, clean.shape)) for _ in range(300)]
    scatter = np.std([d.uv for d in draws], axis=0)
    predicted = np.mean([d.sigma_px for d in draws], axis=0)
    np.testing.assert_allclose(predicted, scatter, rtol=0.2)
    assert np.mean([d.noise_sigma for d in draws]) == pytest.approx(5.0, rel=0.1)


def test_brightest_blob_wins_over_a_hot_pixel():
    image = gaussian_blob()
    image[5, 5] += 400.0
    assert np.allclose(center_of_intensity(image).uv, [30.3, 20.7], atol=1e-3)


@pytest.mark.parametrize("image, match", [
    (np.full((32, 32), 100.0), "no pixel above the threshold"),
    (np.zeros((4, 4, 3)), "2D array"),
])
def test_bad_images_are_one_line_errors(image, match):
    with pytest.raises(PrlearnError, match=match):
        center_of_intensity(image)


def test_nan_pixels_are_named():
    image = gaussian_blob()
    image[3, 4] = np.nan
    with pytest.raises(PrlearnError, match="1 non-finite"):
        center_of_intensity(image)


def test_correct_moves_the_coi_back_along_the_sun_by_the_sphere_offset():
    g = np.radians(75.0)
    sun_uv = np.array([3.0, -4.0])  # any length
    centre = np.array([10.0, 12.0])
    coi = centre + centroid_offset(g, "lambert") * 8.0 * sun_uv / 5.0
    np.testing.assert_allclose(correct(coi, sun_uv, 8.0, g, "lambert"), centre)
    batch = correct(np.stack([coi, coi]), np.stack([sun_uv, sun_uv]), np.array([8.0, 0.0]), np.array([g, g]), "lambert")
    np.testing.assert_allclose(batch, [centre, coi])


def test_correct_refuses_a_missing_sun_direction_and_bad_phase():
    with pytest.raises(PrlearnError, match="sun_uv"):
        correct([1.0, 2.0], [0.0, 0.0], 5.0, 0.5, "lambert")
    np.testing.assert_allclose(correct([1.0, 2.0], [0.0, 0.0], 5.0, 0.0, "lambert"), [1.0, 2.0])
    with pytest.raises(PrlearnError, match="180"):
        correct([1.0, 2.0], [1.0, 0.0], 5.0, np.pi, "lambert")
    with pytest.raises(PrlearnError, match="coi_uv"):
        correct([np.nan, 2.0], [1.0, 0.0], 5.0, 0.5, "lambert")


def test_corrected_bearing_recovers_the_true_line_of_sight():
    camera = PinholeCamera(width=256, height=256, focal_length_m=0.1, pixel_pitch_m=10e-6)
    pos = np.array([0.3, -0.2, 400.0])
    sun = np.array([0.8, 0.3, -0.5])
    sun /= np.linalg.norm(sun)
    radius_m, law = 2.0, "lommel_seeliger"
    g = np.arccos(np.dot(sun, -pos / np.linalg.norm(pos)))
    centre_uv = camera.project(pos)
    radius_px = camera.extent_px(radius_m, np.linalg.norm(pos)) / 2
    coi = centre_uv + centroid_offset(g, law) * radius_px * projected_sun_direction(pos, sun)
    truth = pos / np.linalg.norm(pos)
    raw = angle_between(bearing(camera, coi), truth)
    fixed = angle_between(corrected_bearing(camera, coi, sun, radius_m, np.linalg.norm(pos), law), truth)
    assert raw > 1e-4 and fixed < 1e-3 * raw
    np.testing.assert_allclose(np.linalg.norm(bearing(camera, coi)), 1.0)


def test_core_imports_neither_mitsuba_nor_torch():
    import subprocess
    import sys

    code = "import sys, prlearn.coi; print(sorted(m for m in ('mitsuba', 'torch', 'drjit') if m in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "[]"
