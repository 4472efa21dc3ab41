import numpy as np
import pytest
import torch
from torch import nn

from prlearn.errors import PrlearnError
from prlearn.learn.model import FiveConvNet, InputNormalization, ModelConfig, central_moments, training_flops_per_image


def blob(size=64, centre=(30.0, 33.0), sigma=4.0, peak=0.6, bias=0.0015, noise=0.0, seed=0):
    v, u = np.mgrid[0:size, 0:size]
    image = peak * np.exp(-((u - centre[0]) ** 2 + (v - centre[1]) ** 2) / (2 * sigma**2))
    image[v > centre[1] + sigma] *= 0.3  # asymmetric, so orientation matters
    image += bias + noise * np.random.default_rng(seed).standard_normal(image.shape)
    return torch.tensor(image, dtype=torch.float32)[None, None]


@pytest.mark.parametrize("camera_size", [32, 64, 48])
def test_logits_shape_for_any_camera_size(camera_size):
    net = FiveConvNet(ModelConfig(num_classes=14)).eval()
    out = net(torch.rand(3, 1, camera_size, camera_size))
    assert out.shape == (3, 14) and torch.isfinite(out).all()


def test_layer_order_is_the_seed_figure_7():
    net = FiveConvNet(ModelConfig(norm="none"))
    kinds = [type(m).__name__ for m in net.features if isinstance(m, (nn.Conv2d, nn.MaxPool2d))]
    assert kinds == ["Conv2d", "Conv2d", "MaxPool2d", "Conv2d", "Conv2d", "MaxPool2d", "Conv2d"]
    assert sum(isinstance(m, nn.Linear) for m in net.head) == 4  # three hidden layers + output


@pytest.mark.parametrize("bad", [dict(channels=(8, 8, 8, 8)), dict(kernels=(4, 3, 3, 3, 3)), dict(fc=(10, 10)),
                                 dict(norm="layer"), dict(input_size=30), dict(dropout=1.0)])
def test_bad_model_config_is_a_one_line_error(bad):
    with pytest.raises(PrlearnError, match="model\\."):
        ModelConfig(**bad)


def test_normalization_ignores_exposure_bias_and_position():
    norm = InputNormalization(size=32, quantile=0.25, gamma=0.5, crop_scale=2.5)
    reference = norm(blob())
    brighter = norm(blob(peak=0.3, bias=0.01))
    shifted = norm(blob(centre=(36.0, 27.0)))
    assert torch.allclose(reference, brighter, atol=2e-3)
    assert torch.allclose(reference, shifted, atol=2e-3)


def test_background_is_the_lower_pixel_quantile():
    norm = InputNormalization(size=32, quantile=0.25, gamma=0.5, crop_scale=2.5)
    flat = torch.rand(5, 37 * 41)
    expected = torch.quantile(flat, 0.25, dim=1, keepdim=True, interpolation="lower")
    assert torch.equal(norm.background(flat), expected)


def test_noise_floor_measures_the_background_noise_and_removes_it_from_the_crop():
    """model.noise_floor: sigma from two background quantiles is the read noise, also where the sensor's zero clips a
    quarter of the sky; with it, the crops of one scene at
    read noise 0.1 % and 1 % of full scale differ by under half of what they differ by without it."""
    plain = InputNormalization(size=32, quantile=0.25, gamma=0.5, crop_scale=2.5)
    floored = InputNormalization(size=32, quantile=0.25, gamma=0.5, crop_scale=2.5, noise_floor=3.0)
    quiet, noisy = blob(bias=0.05, noise=0.001), blob(bias=0.05, noise=0.01, seed=1)
    flat = noisy.reshape(1, -1)
    background, sigma = floored.sky(flat)
    assert torch.equal(background, plain.background(flat)) and sigma.item() == pytest.approx(0.01, rel=0.05)
    clipped = blob(bias=0.0015, noise=0.00225).clamp(0, 1).reshape(1, -1)  # read noise 1.5 x the bias: 25 % at 0
    assert floored.sky(clipped)[1].item() == pytest.approx(0.00225, rel=0.2)
    gap = lambda norm: (norm(quiet) - norm(noisy)).abs().mean().item()  # noqa: E731
    assert gap(floored) < 0.5 * gap(plain)
    background = floored(noisy)[0, 0, :4, :4]  # a crop corner: sky only
    assert (background < 0.05).all() and (plain(noisy)[0, 0, :4, :4].mean() > 0.05)
    with pytest.raises(PrlearnError, match="model.noise_floor"):
        ModelConfig(noise_floor=-1.0)
    with pytest.raises(PrlearnError, match="model.background_quantile"):
        InputNormalization(32, 0.45, 0.5, 2.5, noise_floor=3.0)


def test_normalization_gives_one_scale_whatever_the_extent():
    norm = InputNormalization(size=32, quantile=0.25, gamma=1.0, crop_scale=2.5)
    small, large = norm(blob(sigma=3.0)), norm(blob(sigma=6.0))
    assert torch.allclose(small, large, atol=0.06)  # pixel sampling of the small blob; unscaled they differ by ~0.9


def test_flop_count_matches_a_hand_count():
    cfg = ModelConfig(input_size=8, channels=(1, 1, 1, 1, 1), kernels=(1, 1, 1, 1, 1), fc=(1, 1, 1), num_classes=2,
                      head_pool=2)
    convs = 2 * (64 + 64 + 16 + 16 + 4)
    fcs = 2 * (4 * 1 + 1 + 1 + 1 * 2)
    assert training_flops_per_image(cfg) == 3 * (convs + fcs)


def elongated(theta: float) -> torch.Tensor:
    """A smooth, lopsided elongated blob whose major axis points at ``theta`` (radians, image u toward v)."""
    v, u = np.mgrid[0:64, 0:64]
    a = (u - 32) * np.cos(theta) + (v - 31) * np.sin(theta)
    b = -(u - 32) * np.sin(theta) + (v - 31) * np.cos(theta)
    image = np.exp(-(a**2 / 60 + b**2 / 8)) * (1 + 0.8 / (1 + np.exp(-a / 2)))
    return torch.tensor(image, dtype=torch.float32)[None, None]


def test_oriented_crop_is_independent_of_roll():
    oriented = InputNormalization(32, 0.25, 1.0, 2.5, supersample=3, orient=True)
    plain = InputNormalization(32, 0.25, 1.0, 2.5, supersample=3, orient=False)
    reference = oriented(elongated(0.0))
    for theta in (0.7, 2.0, 4.0):
        assert (oriented(elongated(theta)) - reference).abs().max() < 0.02
    assert (plain(elongated(2.0)) - plain(elongated(0.0))).abs().max() > 0.5


@pytest.mark.parametrize("rows, cols", [(slice(10, 20), slice(12, 18)), (slice(12, 18), slice(10, 20))])
def test_oriented_crop_of_an_axis_aligned_blob_is_a_real_crop(rows, cols):
    """A blob whose major axis is exactly vertical (covariance term 0) once collapsed the crop to a point."""
    x = torch.zeros(1, 1, 32, 32)
    x[:, :, rows, cols] = 0.5
    crop = InputNormalization(32, 0.25, 1.0, 2.5, orient=True)(x)[0, 0]
    assert crop.max() > 0.9 and crop.min() < 0.01  # the blob and the background around it
    assert (crop > 0.5).any(dim=0).sum() > (crop > 0.5).any(dim=1).sum()  # major axis along the crop's x


def lopsided_l(mirrored: bool) -> torch.Tensor:
    """An L-shaped blob, brighter at one end, with no mirror symmetry; or its mirror image (columns reversed)."""
    x = torch.zeros(1, 1, 64, 64)
    x[..., 20:40, 25:30] = 1.0
    x[..., 35:40, 25:45] = 0.7
    x[..., 22:26, 30:33] = 0.4
    return torch.flip(x, dims=(3,)) if mirrored else x


def test_mirror_makes_the_crop_of_an_image_and_of_its_mirror_image_the_same():
    for mirror, same in ((True, True), (False, False)):
        norm = InputNormalization(16, 0.25, 1.0, 2.5, supersample=3, orient=True, mirror=mirror)
        gap = (norm(lopsided_l(False)) - norm(lopsided_l(True))).abs().max()
        assert (gap < 1e-4) if same else (gap > 0.5)
        turned = torch.rot90(lopsided_l(True), 1, dims=(2, 3))
        assert (norm(turned) - norm(lopsided_l(True))).abs().max() < 1e-4  # still independent of roll


def test_mirror_needs_orient():
    with pytest.raises(PrlearnError, match="model.mirror"):
        ModelConfig(mirror=True, orient=False)


def test_central_moments_equal_direct_sums_about_the_centroid():
    """The raw-moment product and its binomial expansion give what direct float64 sums give."""
    h, w = 48, 40
    weight = (torch.rand(6, h * w) * (torch.rand(6, h * w) > 0.7)).double()
    weight[:, : h * w // 2] *= 0.2  # lopsided, so the odd moments are far from zero
    mass, uc, vc, mu = central_moments(weight, h, w)
    v, u = torch.meshgrid(torch.arange(h, dtype=torch.float64), torch.arange(w, dtype=torch.float64), indexing="ij")
    du, dv = u.reshape(1, -1) - uc, v.reshape(1, -1) - vc
    assert torch.allclose(mass[:, 0], weight.sum(1) + 1e-6)
    assert torch.allclose(uc[:, 0], (weight * u.reshape(1, -1)).sum(1) / mass[:, 0], rtol=1e-12)
    direct = [(weight * du**p * dv**q).sum(1) for p, q in ((2, 0), (0, 2), (1, 1), (3, 0), (2, 1), (1, 2), (0, 3))]
    assert torch.allclose(mu, torch.stack(direct, dim=1), rtol=1e-9, atol=1e-9)


def test_major_axis_is_the_second_moment_axis_signed_by_the_third_moment():
    norm = InputNormalization(16, 0.25, 0.5, 2.5, orient=True)
    h, w = 24, 20
    weight = torch.rand(5, h * w) * (torch.rand(5, h * w) > 0.6)
    _, _, _, cos, sin, _ = norm.moments(weight, h, w)
    _, uc, vc, mu = central_moments(weight, h, w)
    angle = 0.5 * torch.atan2(2 * mu[:, 2], mu[:, 0] - mu[:, 1])  # the major axis, up to its sign
    along = cos[:, 0].double() * torch.cos(angle) + sin[:, 0].double() * torch.sin(angle)
    assert torch.allclose(along.abs(), torch.ones(5, dtype=torch.float64), atol=1e-5)
    v, u = torch.meshgrid(torch.arange(h, dtype=torch.float64), torch.arange(w, dtype=torch.float64), indexing="ij")
    du, dv = u.reshape(1, -1) - uc, v.reshape(1, -1) - vc
    skew = (weight.double() * (cos.double() * du + sin.double() * dv) ** 3).sum(1)
    assert (skew > 0).all()


def test_lit_radius_is_the_radius_of_gyration_of_the_lit_pixels():
    """A uniformly lit disc of radius R has r_g = R / sqrt(2); a one-pixel glint has r_g 0, whatever the bias."""
    v, u = np.mgrid[0:64, 0:64]
    disc = np.where((u - 31.5) ** 2 + (v - 30.5) ** 2 <= 12.0**2, 0.5, 0.0) + 0.002
    glint = np.full((64, 64), 0.002)
    glint[20, 40] = 0.4
    images = torch.tensor(np.stack([disc, glint]), dtype=torch.float32)[:, None]
    radius = InputNormalization(size=16, quantile=0.25, gamma=0.5, crop_scale=2.5).lit_radius_px(images)
    assert radius[0].item() == pytest.approx(12.0 / np.sqrt(2), rel=0.02)
    assert radius[1].item() == pytest.approx(0.0, abs=1e-3)


def test_a_network_with_a_noise_floor_exports_to_onnx_with_the_same_logits(tmp_path):
    from prlearn.geometry.phase import SEED_BINS
    from prlearn.learn import PhaseBinnedRecognizer
    from prlearn.learn.export import export_recognizer

    torch.manual_seed(0)
    config = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 16), num_classes=3, head_pool=2, noise_floor=3.0)
    recognizer = PhaseBinnedRecognizer([FiveConvNet(config).eval() for _ in SEED_BINS], SEED_BINS, ("a", "b", "c"))
    images = torch.cat([blob(noise=0.002, seed=s) for s in range(4)]).clamp(0, 1).numpy()
    report = export_recognizer(recognizer, tmp_path, images, np.array([10.0, 40.0, 70.0, 120.0], np.float32))
    assert report["max_abs_logit_difference"] < 1e-4


def test_the_same_networks_export_to_the_same_onnx_bytes(tmp_path):
    """A flight model is configuration-managed by its hash: exporting the same weights again (after other graphs
    were traced in the same process) gives the same file, byte for byte."""
    from prlearn.geometry.phase import SEED_BINS
    from prlearn.learn import PhaseBinnedRecognizer
    from prlearn.learn.export import export_recognizer

    torch.manual_seed(0)
    config = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 16), num_classes=3, head_pool=2)
    recognizer = PhaseBinnedRecognizer([FiveConvNet(config).eval() for _ in SEED_BINS], SEED_BINS, ("a", "b", "c"))
    images = torch.cat([blob(noise=0.002, seed=s) for s in range(2)]).clamp(0, 1).numpy()
    phase = np.array([10.0, 120.0], np.float32)
    export_recognizer(recognizer, tmp_path / "first", images, phase)
    export_recognizer(recognizer, tmp_path / "second", images, phase)
    for name in ("bin0.onnx", "recognizer.onnx"):
        assert (tmp_path / "first" / name).read_bytes() == (tmp_path / "second" / name).read_bytes()
