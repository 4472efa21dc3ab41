import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.geometry.phase import SEED_BINS, PhaseBin, bin_for_phase, phase_angle, sun_direction_at_phase
from prlearn.geometry.rotations import matrix_to_quat, quat_to_matrix, random_rotations, rotation_about_axis


def test_quaternion_convention_is_hamilton_active_scalar_first():
    # 90 deg about +z: (w, x, y, z) = (cos 45, 0, 0, sin 45) takes +x to +y.
    r = quat_to_matrix(np.array([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]))
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotation_about_axis(np.array([0, 0, 1.0]), np.pi / 2), r, atol=1e-12)


def test_matrix_quaternion_round_trip_including_half_turns():
    rng = np.random.default_rng(1)
    rs = np.concatenate([random_rotations(rng, 200), np.diag([1.0, -1, -1])[None], np.diag([-1.0, -1, 1])[None]])
    np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(rs)), rs, atol=1e-9)


def test_random_rotations_are_uniform():
    r = random_rotations(np.random.default_rng(0), 20000)
    # Haar measure: every matrix entry has mean 0 (each column is uniform on the sphere).
    assert np.abs(r.mean(axis=0)).max() < 0.02
    np.testing.assert_allclose(np.linalg.det(r), 1.0)


def test_sun_at_requested_phase():
    rng = np.random.default_rng(0)
    c = rng.standard_normal((500, 3))
    g = rng.uniform(0, np.pi * 0.99, 500)
    s = sun_direction_at_phase(c, g, rng.uniform(0, 2 * np.pi, 500))
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0)
    np.testing.assert_allclose(phase_angle(s, c), g, atol=1e-9)


def test_seed_bins_route_operational_ranges():
    np.testing.assert_array_equal(bin_for_phase(np.array([0, 29.9, 30, 56, 100, 134, 135])), [0, 0, 1, 2, 3, 4, -1])
    assert SEED_BINS[1].range_for_split("train") == (26.0, 60.0)
    assert SEED_BINS[1].range_for_split("test") == (30.0, 56.0)


@pytest.mark.parametrize("rng_deg", [(-1.0, 10.0), (10.0, 180.0), (20.0, 20.0)])
def test_bad_phase_ranges_are_user_errors(rng_deg):
    with pytest.raises(PrlearnError, match="train_deg"):
        PhaseBin(0, rng_deg, (0.0, 10.0))
