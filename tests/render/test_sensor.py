import numpy as np
import pytest

from prlearn.errors import PrlearnError
from prlearn.render.sensor import SensorModel, blur_each, gaussian_kernel, sensor_rng


def _scene():
    img = np.zeros((2, 32, 32))
    img[:, 14:18, 12:20] = 0.2
    return img


def test_noise_is_reproducible_from_the_image_seed():
    s = SensorModel("crisp")
    a = s.apply(_scene(), [sensor_rng(7, "crisp"), sensor_rng(8, "crisp")])
    b = s.apply(_scene(), [sensor_rng(7, "crisp"), sensor_rng(8, "crisp")])
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[0], a[1])  # different seeds, different noise
    assert not np.array_equal(a[0], s.apply(_scene()[:1], [sensor_rng(7, "blurry")])[0])


def test_blur_conserves_flux_and_spreads_light():
    crisp, blurry = SensorModel("c", psf_sigma_px=0.5), SensorModel("b", psf_sigma_px=2.0)
    img = _scene()
    assert blurry.blur(img).sum() == pytest.approx(img.sum(), rel=1e-6)
    assert blurry.blur(img).max() < crisp.blur(img).max()


def test_auto_exposure_bias_and_quantisation():
    s = SensorModel("c", psf_sigma_px=0.0, read_noise_e=0.0, bias_dn=100.0, full_well_e=65535.0, peak_fraction=0.5)
    out = s.apply(_scene(), [np.random.default_rng(0)] * 2)
    assert out.dtype == np.uint16
    assert out[0, 0, 0] == 100  # dark pixel: bias only
    # Peak at half the full well: 32767.5 e- at 1 e-/DN, Poisson spread ~181 DN.
    assert abs(out[0, 15, 15] - 100 - 32767.5) < 5 * np.sqrt(32767.5)
    saturating = SensorModel("c", exposure=1e9).apply(_scene(), [np.random.default_rng(0)] * 2)
    assert saturating.max() == 65535


def test_bad_sensor_settings_name_the_field():
    with pytest.raises(PrlearnError, match="sensor 'x'.psf_sigma_px"):
        SensorModel("x", psf_sigma_px=-1.0)
    with pytest.raises(PrlearnError, match="exposure"):
        SensorModel("x", exposure="bright")


@pytest.mark.parametrize("sigma", [0.0, 1e-20, 0.3, 1.1, 2.5, 6.0])
def test_per_image_blur_equals_scipys_gaussian_filter_bit_for_bit(sigma):
    rng = np.random.default_rng(3)
    radiance = np.zeros((4, 40, 48))
    radiance[0, 10:22, 14:30] = rng.random((12, 16))  # inside the frame
    radiance[1, 0:6, 40:48] = rng.random((6, 8))      # against two edges: the constant mode's zeros matter
    radiance[2, 20, 5] = 1.0                          # one pixel
    # radiance[3] stays dark
    source = np.array([0, 1, 2, 3, 0, 1])
    sigmas = np.array([sigma, sigma, sigma, sigma, 0.8, 1.7])
    out = blur_each(radiance, sigmas, source)
    for k, (i, s) in enumerate(zip(source, sigmas)):
        np.testing.assert_array_equal(out[k], SensorModel("x", psf_sigma_px=s).blur(radiance[i][None])[0])
    assert out[3].max() == 0.0


def test_gaussian_kernel_is_normalised_and_truncated_at_four_sigma():
    kernel = gaussian_kernel(1.5)
    assert len(kernel) == 2 * 6 + 1 and kernel.sum() == pytest.approx(1.0)
    np.testing.assert_array_equal(kernel, kernel[::-1])
