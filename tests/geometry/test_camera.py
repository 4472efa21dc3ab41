import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.geometry.camera import PinholeCamera


def test_principal_point_is_image_centre_in_pixel_centre_coordinates():
    cam = PinholeCamera(width=64, height=48)
    assert (cam.cx, cam.cy) == (31.5, 23.5)
    np.testing.assert_allclose(cam.project(np.array([0.0, 0.0, 5.0])), [31.5, 23.5])


def test_projection_follows_opencv_axes():
    cam = PinholeCamera()
    u, v = cam.project(np.array([1.0, 2.0, 1000.0]))
    assert u > cam.cx and v > cam.cy  # x right, y down
    np.testing.assert_allclose([u, v], [cam.cx + cam.fx / 1000, cam.cy + 2 * cam.fx / 1000])


def test_pixel_rays_invert_projection():
    cam = PinholeCamera(width=32, height=32)
    u, v = np.array([0.0, 10.3, 31.0]), np.array([5.0, 31.0, 0.2])
    rays = cam.pixel_rays(u, v)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1.0)
    np.testing.assert_allclose(cam.project(rays * 7.0), np.stack([u, v], 1), atol=1e-9)


def test_range_for_extent_inverts_extent():
    cam = PinholeCamera()
    d = cam.range_for_extent(3.0, np.array([1.0, 8.0, 48.0]))
    np.testing.assert_allclose(cam.extent_px(3.0, d), [1.0, 8.0, 48.0])


def test_bad_optics_are_user_errors():
    with pytest.raises(PrlearnError, match="focal_length_m"):
        PinholeCamera(focal_length_m=0.0)
