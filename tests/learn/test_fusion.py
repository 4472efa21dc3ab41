"""Track fusion: the posterior of a track, its correlation correction, the sequential decision and bad input."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.special import log_softmax, softmax

from prlearn.errors import PrlearnError
from prlearn.learn.fusion import TrackFusion, effective_frames, fit_correlation


def test_without_correction_fusion_is_the_sum_of_per_frame_log_probabilities():
    z = np.random.default_rng(0).normal(size=(7, 5)) * 2
    expected = softmax(np.cumsum(log_softmax(z, axis=1), axis=0), axis=1)
    for fusion in (TrackFusion(0.0), TrackFusion(0.0, "ar1"), TrackFusion(0.7, "independent")):
        assert np.allclose(fusion.posterior(z), expected, atol=1e-12)


def test_a_track_of_identical_frames_is_no_more_confident_than_the_correction_allows():
    frame = np.array([2.0, 0.5, 0.0, -1.0])
    track = np.tile(frame, (30, 1))
    p1 = softmax(frame)
    for rho in (0.25, 0.5, 1.0):
        post = TrackFusion(rho).posterior(track)
        n_eff = effective_frames(np.arange(1, 31), rho)
        assert np.allclose(post, softmax(n_eff[:, None] * np.log(p1)[None], axis=1), atol=1e-12)
        bound = softmax(np.log(p1) / rho)  # n identical frames count as at most 1 / rho under this model
        assert np.all(post[:, 0] <= bound[0] + 1e-12)
    assert np.allclose(TrackFusion(1.0).posterior(track), p1)  # fully correlated: one frame's worth
    assert np.allclose(TrackFusion(1.0, "ar1").posterior(track), p1)
    assert TrackFusion(0.0).posterior(track)[-1, 0] > 0.999999  # plain summing: certainty from one view


def test_ar1_effective_frames_follow_the_variance_of_a_mean_of_correlated_terms():
    n = np.arange(1, 25)
    for rho in (0.0, 0.3, 0.8, 1.0):
        brute = [k / (1 + 2 * sum((1 - j / k) * rho**j for j in range(1, k))) for k in n]
        assert np.allclose(effective_frames(n, rho, "ar1"), brute)
    assert np.allclose(effective_frames(n, 0.4, "equicorrelated"), n / (1 + (n - 1) * 0.4))


def test_a_track_fused_frame_by_frame_equals_the_whole_track():
    z = np.random.default_rng(1).normal(size=(80, 6))  # past the running track's first table of weights
    for fusion in (TrackFusion(0.3), TrackFusion(0.6, "ar1")):
        running = fusion.start()
        steps = np.array([running.update(row) for row in z])
        assert running.frames == 80
        assert np.allclose(steps, fusion.posterior(z), atol=1e-12)
        whole = fusion.novelty(z)
        assert running.novelty == pytest.approx({k: v[-1] for k, v in whole.items()}, abs=1e-12)


def test_the_sequential_decision_stops_at_the_first_frame_past_the_threshold():
    z = np.array([[1.0, 0.0, 0.0]] * 3 + [[8.0, 0.0, 0.0]] * 3)
    fusion = TrackFusion(0.0)
    post = fusion.posterior(z)[:, 0]
    decision = fusion.decide(z, threshold=0.99)
    first = int(np.flatnonzero(post >= 0.99)[0]) + 1
    assert (decision.label, decision.frames, decision.confident) == (0, first, True)
    early = fusion.decide(z, threshold=0.99, max_frames=2)
    assert (early.frames, early.confident) == (2, False) and early.confidence == pytest.approx(post[1])


def test_the_fitted_correlation_tells_repeated_frames_from_independent_ones():
    rng = np.random.default_rng(2)
    labels = rng.integers(0, 4, 300)
    def frames(independent: bool) -> np.ndarray:  # noqa: E306
        noise = rng.normal(size=(300, 12 if independent else 1, 4)) * 1.5
        z = 1.5 * np.eye(4)[labels][:, None, :] + noise
        return z if independent else np.repeat(z, 12, axis=1)
    assert fit_correlation(frames(True), labels).correlation < 0.15
    assert fit_correlation(frames(False), labels).correlation > 0.85
    assert fit_correlation(frames(False), labels, "ar1").correlation > 0.85


def test_bad_tracks_are_one_line_errors():
    fusion = TrackFusion(0.2)
    with pytest.raises(PrlearnError, match="empty track"):
        fusion.posterior(np.zeros((0, 5)))
    nan = np.zeros((4, 5))
    nan[2, 1] = np.nan  # what recognizer.onnx gives for a frame outside every bin
    with pytest.raises(PrlearnError, match="frame 2 is not finite.*outside every bin"):
        fusion.posterior(nan)
    with pytest.raises(PrlearnError, match="frame 0 is not finite"):
        fusion.start().update(nan[2])
    with pytest.raises(PrlearnError, match="fusion.correlation"):
        TrackFusion(1.5)
    with pytest.raises(PrlearnError, match="fusion.model"):
        TrackFusion(0.2, "markov")
    with pytest.raises(PrlearnError, match="no frame yet"):
        fusion.start().posterior  # noqa: B018 (the property raises)


def test_a_frame_outside_every_bin_is_refused_before_it_reaches_a_track():
    import torch

    from prlearn.geometry.phase import SEED_BINS
    from prlearn.learn import FiveConvNet, ModelConfig, PhaseBinnedRecognizer

    config = ModelConfig(channels=(4, 4, 8, 8, 8), fc=(8, 8, 8), num_classes=3)
    recognizer = PhaseBinnedRecognizer([FiveConvNet(config) for _ in SEED_BINS], SEED_BINS, ("a", "b", "c"))
    with pytest.raises(PrlearnError, match="phase_deg: 150.00 deg is outside every operational bin"):
        recognizer(torch.zeros(3, 1, 32, 32), torch.tensor([20.0, 21.0, 150.0]))


def test_fusion_imports_without_torch():
    code = ("import sys, numpy as np; from prlearn.learn import TrackFusion; TrackFusion(0.3).posterior(np.zeros((3, 4))); "
            "print(sorted(m for m in ('torch', 'lightning', 'mitsuba', 'matplotlib') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
