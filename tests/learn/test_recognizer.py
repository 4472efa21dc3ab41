import pytest
import torch
from torch import nn

from prlearn.errors import PrlearnError
from prlearn.geometry.phase import SEED_BINS
from prlearn.learn.recognizer import PhaseBinnedRecognizer


class Constant(nn.Module):
    """A stand-in bin network whose logits say which bin it is."""

    def __init__(self, k: int, classes: int = 5):
        super().__init__()
        self.k, self.classes = k, classes

    def forward(self, image):
        out = torch.zeros(image.shape[0], self.classes)
        out[:, self.k] = 1.0
        return out + 0.0 * image.mean()


def recognizer(routing="operational"):
    return PhaseBinnedRecognizer([Constant(k) for k in range(5)], SEED_BINS, tuple("abcde"), routing).eval()


def test_each_image_goes_to_the_bin_of_its_operational_range():
    phases = torch.tensor([0.0, 29.9, 30.0, 55.0, 56.0, 81.9, 82.0, 108.0, 133.0, 134.0])
    expected = [0, 0, 1, 1, 2, 2, 3, 4, 4, 4]
    out = recognizer()(torch.rand(len(phases), 1, 8, 8), phases)
    assert out.argmax(1).tolist() == expected


def test_blend_averages_the_networks_trained_on_the_phase_and_only_those():
    # SEED_BINS train on 0-34, 26-60, 52-86, 78-112, 104-138 deg.
    phases = torch.tensor([10.0, 26.0, 34.0, 40.0, 58.0, 100.0, 110.0, 134.0])
    expected = torch.tensor([[1, 0, 0, 0, 0], [.5, .5, 0, 0, 0], [.5, .5, 0, 0, 0], [0, 1, 0, 0, 0],
                             [0, .5, .5, 0, 0], [0, 0, 0, 1, 0], [0, 0, 0, .5, .5], [0, 0, 0, 0, 1]])
    out = recognizer("blend")(torch.rand(len(phases), 1, 8, 8), phases)
    torch.testing.assert_close(out, expected)  # Constant(k) puts logit 1 on class k


def test_unknown_routing_is_a_one_line_error():
    with pytest.raises(PrlearnError, match="routing: must be one of"):
        recognizer("nearest")


def test_phase_outside_every_bin_is_an_error_naming_the_angle():
    with pytest.raises(PrlearnError, match="150.00 deg is outside every operational bin"):
        recognizer()(torch.rand(2, 1, 8, 8), torch.tensor([10.0, 150.0]))


@pytest.mark.parametrize("routing", ["operational", "blend"])
def test_traced_routing_matches_eager_and_marks_outside_with_nan(routing):
    rec = recognizer(routing)
    phases = torch.tensor([5.0, 28.0, 40.0, 70.0, 100.0, 106.0, 120.0])
    images = torch.rand(len(phases), 1, 8, 8)
    traced = torch.jit.trace(rec, (images, phases), check_trace=False)
    assert torch.equal(traced(images, phases), rec(images, phases))
    out = traced(images[:1], torch.tensor([170.0]))
    assert torch.isnan(out).all()
    out = traced(images[:1], torch.tensor([136.0]))  # inside bin 4's training range, outside every operational one
    assert torch.isnan(out).all()
