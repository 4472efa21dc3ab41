import numpy as np
import pytest
import torch

from prlearn.errors import PrlearnError
from prlearn.learn.evaluation import mahalanobis_fit_images
from prlearn.learn.metrics import auroc, rejection_at_recall
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.novelty import BinReference, ClassGaussians, embed_all
from prlearn.render import render_dataset


def test_points_far_from_every_class_score_higher():
    rng = np.random.default_rng(0)
    means = np.array([[0.0, 0.0], [10.0, 0.0]])
    labels = rng.integers(0, 2, 500)
    features = means[labels] + rng.normal(0, 1, (500, 2))
    fit = ClassGaussians.fit(features, labels, 2)
    assert np.allclose(fit.means, means, atol=0.2)
    known = fit.score(means + rng.normal(0, 1, (2, 2)))
    novel = fit.score(np.array([[5.0, 8.0], [-9.0, 3.0]]))
    assert novel.min() > 10 * known.max()


def test_anisotropic_spread_is_measured_in_its_own_units():
    rng = np.random.default_rng(1)
    features = rng.normal(0, 1, (2000, 2)) * [10.0, 0.1]
    fit = ClassGaussians.fit(features, np.zeros(2000, dtype=int), 1)
    along, across = fit.score(np.array([[10.0, 0.0], [0.0, 0.5]]))
    assert along < across  # 1 sigma along the long axis is closer than 5 sigma across


def test_missing_class_is_an_error():
    with pytest.raises(PrlearnError, match="features of 1 of 3 classes"):
        ClassGaussians.fit(np.zeros((4, 2)), np.zeros(4, dtype=int), 3)


def test_per_bin_reference_turns_scores_into_each_bins_own_quantiles():
    rng = np.random.default_rng(2)
    bins = np.repeat([0, 1], 1000)
    known = np.where(bins == 0, rng.normal(0, 1, 2000), rng.normal(10, 3, 2000))  # bin 1 much less sure
    ref = BinReference.fit(known, bins, 2)
    q = ref.quantile_of(np.array([0.0, 10.0, 4.0, 4.0]), np.array([0, 1, 0, 1]))
    assert np.allclose(q[:2], 0.5, atol=0.05)  # each bin's median is its own middle
    assert q[2] > 0.99 and q[3] < 0.05  # the same raw score is novel in bin 0 and ordinary in bin 1
    t0, t1 = ref.thresholds(0.95)
    assert abs(t0 - 1.645) < 0.15 and abs(t1 - (10 + 3 * 1.645)) < 0.5


def test_per_bin_thresholds_beat_one_threshold_when_bins_differ_in_confidence():
    rng = np.random.default_rng(3)
    bins = np.repeat([0, 1], 2000)
    known = np.where(bins == 0, rng.normal(0, 1, 4000), rng.normal(4, 1, 4000))
    novel = np.where(bins == 0, rng.normal(3, 1, 4000), rng.normal(7, 1, 4000))
    ref = BinReference.fit(known[::2], bins[::2], 2)  # fit on half, score the other half
    kq, nq = ref.quantile_of(known[1::2], bins[1::2]), ref.quantile_of(novel[1::2], bins[1::2])
    assert auroc(kq, nq) > auroc(known[1::2], novel[1::2]) + 0.05
    assert rejection_at_recall(kq, nq, 0.95) > rejection_at_recall(known[1::2], novel[1::2], 0.95) + 0.1


def test_a_bin_without_reference_images_is_an_error():
    with pytest.raises(PrlearnError, match=r"no known reference images in bin\(s\) \[1\]"):
        BinReference.fit(np.zeros(3), np.zeros(3, dtype=int), 2)


def test_embedding_is_the_last_hidden_layer():
    net = FiveConvNet(ModelConfig(num_classes=5)).eval()
    images = np.random.default_rng(0).random((3, 1, 48, 48), dtype=np.float32)
    features = embed_all(net, images)
    assert features.shape == (3, 64)
    with torch.no_grad():
        logits = net(torch.from_numpy(images)).numpy()
    assert np.allclose(net.head[-1](torch.from_numpy(features)).detach().numpy(), logits, atol=1e-5)


def test_the_mahalanobis_fit_subset_keeps_every_object_and_its_size(tiny_spec):
    spec = tiny_spec(images_per_object_per_bin=8)  # 4 train views per object and bin
    render_dataset(spec, progress=False)
    names = ("voyager", "bennu")
    subset = mahalanobis_fit_images(spec.path, 2, ("crisp", "blurry"), names, limit=8)
    for k in (0, 1):
        assert len(subset[k]) == 2 * 2 * 2  # every 2nd of 4 views, 2 objects, 2 sensors: 8 images
        assert set(subset[k].objects) == set(names)
    everything = mahalanobis_fit_images(spec.path, 2, ("crisp", "blurry"), names, limit=None)
    assert len(everything[0]) == 4 * 2 * 2
