import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.learn.augment import Augmentation, move_pixels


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
    out = move_pixels(x, shifts=shifts)
    for i, (dy, dx) in enumerate(shifts.tolist()):
        assert torch.equal(out[i], torch.roll(x[i], (dy, dx), dims=(1, 2)))


def test_turn_mirror_and_shift_in_one_gather_equal_torch_rot90_flip_and_roll():
    x = torch.rand(8, 2, 7, 7, generator=torch.Generator().manual_seed(4))
    turns = torch.tensor([0, 1, 2, 3, 1, 2, 3, 0])
    mirrored = torch.tensor([False, False, True, True, True, False, True, True])
    shifts = torch.tensor([[0, 0], [1, -2], [-3, 3], [2, 2], [-2, -1], [0, 6], [5, 0], [-1, 1]])
    out = move_pixels(x, turns, mirrored, shifts)
    for i in range(len(x)):
        expected = torch.rot90(x[i], int(turns[i]), dims=(1, 2))
        expected = torch.flip(expected, dims=(2,)) if mirrored[i] else expected
        assert torch.equal(out[i], torch.roll(expected, tuple(shifts[i].tolist()), dims=(1, 2)))


def test_quarter_turns_need_square_images():
    with pytest.raises(PrlearnError, match="optim.augment.rot90"):
        move_pixels(torch.zeros(2, 1, 8, 6), turns=torch.tensor([1, 0]))


def test_same_generator_seed_same_batch():
    aug = Augmentation(flip=True, noise_std=0.05, flux_scale=(0.5, 1.5))
    a = aug(images(), torch.Generator().manual_seed(3))
    b = aug(images(), torch.Generator().manual_seed(3))
    assert torch.equal(a, b) and a.min() >= 0 and a.max() <= 1


def test_bad_settings():
    with pytest.raises(PrlearnError, match="optim.augment.flux_scale"):
        Augmentation(flux_scale=(1.2, 0.8))
