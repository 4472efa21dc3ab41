import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.learn.augment import Augmentation, CropJitter, cyclic_shifts, quarter_turns
from prlearn.learn.model import FiveConvNet, ModelConfig


def images(n=16, size=12):
    return torch.rand(n, 1, size, size, generator=torch.Generator().manual_seed(0)) * 0.8


def test_everything_off_is_the_identity():
    x = images()
    off = Augmentation(rot90=False, shift_px=0)
    assert torch.equal(off(x, torch.Generator().manual_seed(1)), x)


def test_rotations_are_exact_quarter_turns_of_each_image():
    x = images()
    out = Augmentation(rot90=True, shift_px=0)(x, torch.Generator().manual_seed(2))
    turns = [next(k for k in range(4) if torch.equal(torch.rot90(x[i], k, dims=(1, 2)), out[i])) for i in range(len(x))]
    assert len(set(turns)) > 1  # not all the same turn


def test_shifts_are_cyclic_rolls_of_each_image():
    x = images(n=5, size=9)
    shifts = torch.tensor([[0, 0], [1, -2], [-1, 3], [2, 2], [-2, -1]])
    out = cyclic_shifts(x, shifts)
    for i, (dy, dx) in enumerate(shifts.tolist()):
        assert torch.equal(out[i], torch.roll(x[i], (dy, dx), dims=(1, 2)))


def test_quarter_turns_need_square_images():
    with pytest.raises(PrlearnError, match="optim.augment.rot90"):
        quarter_turns(torch.zeros(2, 1, 8, 6), torch.tensor([1, 0]))


def test_same_generator_seed_same_batch():
    aug = Augmentation(flip=True, noise_std=0.05, flux_scale=(0.5, 1.5))
    a = aug(images(), torch.Generator().manual_seed(3))
    b = aug(images(), torch.Generator().manual_seed(3))
    assert torch.equal(a, b) and a.min() >= 0 and a.max() <= 1


def test_bad_settings():
    with pytest.raises(PrlearnError, match="optim.augment.flux_scale"):
        Augmentation(flux_scale=(1.2, 0.8))
    with pytest.raises(PrlearnError, match="optim.augment.crop_rotation_deg: must be >= 0"):
        Augmentation(crop_rotation_deg=-5)


def test_crop_jitter_stays_within_its_limits():
    torch.manual_seed(0)
    n = 2000
    angle = torch.rand(n, 1) * 6.28
    uc, vc, half = torch.full((n, 1), 30.0), torch.full((n, 1), 20.0), torch.full((n, 1), 4.0)
    u2, v2, h2, c2, s2 = CropJitter(10.0, 0.1, 0.05)(uc, vc, half, torch.cos(angle), torch.sin(angle))
    turn = torch.rad2deg(torch.remainder(torch.atan2(s2, c2) - angle + torch.pi, 2 * torch.pi) - torch.pi)
    assert turn.abs().max() <= 10.0 + 1e-3 and turn.abs().max() > 9.0  # fills the range, not beyond it
    torch.testing.assert_close(c2**2 + s2**2, torch.ones(n, 1))  # still a rotation
    ratio = h2 / half
    assert ratio.min() >= torch.exp(torch.tensor(-0.1)) - 1e-6 and ratio.max() <= torch.exp(torch.tensor(0.1)) + 1e-6
    assert ((u2 - uc) / h2).abs().max() <= 0.05 + 1e-6 and ((v2 - vc) / h2).abs().max() > 0.04
    assert Augmentation().crop_jitter() is None  # all zero: nothing to do


def test_crop_jitter_moves_the_training_crop_only():
    config = ModelConfig(orient=True, crop_supersample=1)
    net = FiveConvNet(config)
    x = torch.zeros(4, 1, 32, 32)
    x[:, :, 10:20, 12:18] = 0.5  # an elongated blob
    reference = net.normalize(x)
    net.normalize.crop_jitter = CropJitter(20.0, 0.1, 0.1)
    net.eval()
    assert torch.equal(net.normalize(x), reference)  # evaluation and ONNX export never jitter
    net.train()
    torch.manual_seed(1)
    assert not torch.allclose(net.normalize(x), reference, atol=1e-3)
