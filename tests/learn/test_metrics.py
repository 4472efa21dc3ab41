import numpy as np
import pytest

from prlearn.learn import metrics


def test_auroc_of_separated_reversed_and_identical_scores():
    assert metrics.auroc(np.array([0.1, 0.2]), np.array([0.5, 0.9])) == 1.0
    assert metrics.auroc(np.array([0.5, 0.9]), np.array([0.1, 0.2])) == 0.0
    assert metrics.auroc(np.ones(4), np.ones(3)) == 0.5


def test_auroc_agrees_with_pair_counting():
    rng = np.random.default_rng(1)
    known, novel = rng.normal(0, 1, 200), rng.normal(1, 1, 150)
    pairs = (novel[None, :] > known[:, None]).mean()
    assert metrics.auroc(known, novel) == pytest.approx(pairs, abs=1e-12)


def test_auroc_by_group_scores_each_novel_object_against_all_known():
    known = np.array([0.0, 0.1, 0.2, 0.3])
    novel = np.array([0.9, 0.8, 0.05, 0.15])
    groups = np.array(["easy", "easy", "hard", "hard"])
    by_group = metrics.auroc_by_group(known, novel, groups)
    assert by_group == {"easy": 1.0, "hard": pytest.approx(metrics.auroc(known, novel[2:]))}
    assert by_group["hard"] == 0.375  # 3 of the 8 (known, novel) pairs have the novel image higher


def test_rejection_at_recall():
    known = np.linspace(0, 1, 101)
    novel = np.array([0.9, 0.96, 0.99, 2.0])
    assert metrics.rejection_at_recall(known, novel, 0.95) == 0.75


def test_calibration_error_is_zero_when_confidence_matches_accuracy():
    # 10 images at 80 % confidence of which 8 are right, 10 at 100 % all right.
    probs = np.array([[0.8, 0.2]] * 10 + [[1.0, 0.0]] * 10)
    labels = np.array([0] * 8 + [1] * 2 + [0] * 10)
    assert metrics.expected_calibration_error(probs, labels) == pytest.approx(0.0, abs=1e-6)  # torchmetrics: float32
    assert metrics.expected_calibration_error(probs, np.ones(20, dtype=int)) > 0.5


def test_energy_and_max_softmax_rank_a_flat_output_as_more_novel():
    peaked, flat = np.array([[10.0, 0.0, 0.0]]), np.array([[1.0, 1.0, 1.0]])
    for name in ("energy", "max_softmax"):
        assert metrics.novelty_scores(flat)[name] > metrics.novelty_scores(peaked)[name]


def test_confusion_counts():
    c = metrics.confusion_matrix(np.array([0, 0, 1, 2]), np.array([0, 1, 1, 0]), 3)
    assert c.tolist() == [[1, 1, 0], [0, 1, 0], [1, 0, 0]]


def test_a_bin_with_no_large_image_reports_null_not_nan():
    """A small test set can have a bin with no image at the large extent: its accuracy there is None (JSON null,
    an empty CSV cell, "none" in the printed summary), never NaN, which is not JSON."""
    import json

    from prlearn.learn.data import BinImages
    from prlearn.learn.evaluation import accuracy_by_bin
    from prlearn.learn.reporting import summary_lines

    n = 4
    data = BinImages(paths=[None] * n, labels=np.zeros(n, int), phase_deg=np.zeros(n), objects=np.array(["a"] * n),
                     extent_px=np.array([20.0, 10.0, 10.0, 12.0]), sensors=np.array(["crisp"] * n),
                     bins=np.array([0, 0, 1, 1]))
    rows = accuracy_by_bin(data, np.array([True, False, True, True]), 16.0)
    assert [(r["accuracy"], r["accuracy_extent_ge_16px"], r["count_extent_ge_16px"]) for r in rows] == \
        [(0.5, 1.0, 1), (1.0, None, 0)]
    json.dumps(rows, allow_nan=False)  # raises on NaN
    report = {"accuracy": 0.75, "test_images": n, "expected_calibration_error": 0.0, "accuracy_by_bin": rows,
              "novelty": {}, "run_dir": "RUN"}
    assert summary_lines(report)[3].split()[-1] == "none"
    assert metrics.accuracy(np.array([True]), np.array([False])) is None
