"""Temperature scaling: the fit recovers a known over-confidence, and a calibrated network keeps its argmax."""

import numpy as np
import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.learn.calibration import fit_temperature, nll
from prlearn.learn.model import FiveConvNet, ModelConfig


def _overconfident(factor: float, n: int = 4000, classes: int = 14, seed: int = 0):
    """Labels drawn from softmax(z): z is calibrated, factor * z is over-confident by ``factor``."""
    rng = np.random.default_rng(seed)
    z = rng.normal(0.0, 2.0, (n, classes))
    p = np.exp(z - z.max(1, keepdims=True))
    p /= p.sum(1, keepdims=True)
    labels = np.array([rng.choice(classes, p=row) for row in p])
    return factor * z, labels


@pytest.mark.parametrize("factor", [0.5, 1.0, 3.0])
def test_fit_recovers_the_temperature_that_undoes_a_known_scaling(factor):
    logits, labels = _overconfident(factor)
    t = fit_temperature(logits, labels)
    assert t == pytest.approx(factor, rel=0.1)
    assert nll(logits, labels, t) <= nll(logits, labels) + 1e-12


def test_empty_validation_set_is_a_one_line_error():
    with pytest.raises(PrlearnError, match="calibration"):
        fit_temperature(np.zeros((0, 3)), np.zeros(0, dtype=int))


def test_the_temperature_divides_the_logits_and_is_not_a_trained_weight():
    net = FiveConvNet(ModelConfig(channels=(4, 4, 8, 8, 8), fc=(16, 16, 16), head_pool=2)).eval()
    x = torch.rand(3, 1, 32, 32, generator=torch.Generator().manual_seed(0))
    with torch.no_grad():
        raw = net(x)
        net.temperature.fill_(2.5)
        scaled = net(x)
    torch.testing.assert_close(scaled, raw / 2.5)
    assert torch.equal(scaled.argmax(1), raw.argmax(1))
    assert "temperature" not in net.state_dict()  # checkpoints and warm starts never carry it
