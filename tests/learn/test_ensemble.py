import numpy as np
import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.geometry.phase import SEED_BINS
from prlearn.learn.ensemble import MemberMean
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from tests.learn.test_model import blob

SMALL = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 12), num_classes=3, head_pool=2)


def members(count: int, config: ModelConfig = SMALL, temperatures=(0.7, 1.3, 1.0)) -> list[FiveConvNet]:
    torch.manual_seed(0)
    nets = [FiveConvNet(config).eval() for _ in range(count)]
    for net, t in zip(nets, temperatures):
        net.temperature.fill_(t)
    return nets


def images(count: int = 4) -> torch.Tensor:
    return torch.cat([blob(noise=0.002, seed=s, centre=(28.0 + s, 33.0)) for s in range(count)]).clamp(0, 1)


def test_the_ensemble_gives_the_mean_of_its_members_calibrated_logits():
    nets, x = members(3), images()
    with torch.no_grad():
        expected = torch.stack([net(x) for net in nets]).mean(dim=0)  # each divided by its own temperature
        out = MemberMean(nets)(x)
    torch.testing.assert_close(out, expected)
    assert not torch.allclose(out, nets[0](x).detach())  # the members differ, so the mean is not one of them


def test_an_ensemble_of_one_is_the_network():
    net, x = members(1)[0], images()
    with torch.no_grad():
        torch.testing.assert_close(MemberMean([net])(x), net(x))


def test_an_image_no_network_can_recognise_gets_nan_logits_from_the_ensemble():
    x = images(2)
    x[1] = 0.3  # a constant frame: no object above the background
    with torch.no_grad():
        out = MemberMean(members(2))(x)
    assert torch.isfinite(out[0]).all() and torch.isnan(out[1]).all()


def test_the_ensemble_features_are_the_members_side_by_side():
    nets, x = members(2), images()
    with torch.no_grad():
        features = MemberMean(nets).embed(x)
        torch.testing.assert_close(features, torch.cat([net.embed(x) for net in nets], dim=1))
    assert features.shape == (4, 2 * SMALL.fc[-1])


def test_members_of_two_architectures_are_a_one_line_error():
    mixed = [*members(1), *members(1, ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 12), num_classes=3,
                                                      head_pool=2, noise_floor=3.0))]
    with pytest.raises(PrlearnError, match="ensemble: the members have 2 different model configs"):
        MemberMean(mixed)


def test_an_ensemble_recognizer_exports_to_onnx_with_the_same_logits(tmp_path):
    from prlearn.learn.export import export_recognizer

    ensembles = [MemberMean(members(2)) for _ in SEED_BINS]
    recognizer = PhaseBinnedRecognizer(ensembles, SEED_BINS, ("a", "b", "c"))
    report = export_recognizer(recognizer, tmp_path, images().numpy(), np.array([10.0, 40.0, 70.0, 120.0], np.float32))
    assert report["max_abs_logit_difference"] < 1e-4
