"""Classification metrics on logits: confusion, calibration, novelty scores and their ROC area.

Numpy [N, C] logits and [N] integer labels in, numbers out; the statistics come from the
libraries that define them (torchmetrics for the confusion matrix and the calibration
error, SciPy for the softmax, log-sum-exp and the Mann-Whitney U statistic).
"""

from __future__ import annotations

import numpy as np
import torch
from scipy.special import logsumexp
from scipy.special import softmax as _softmax
from scipy.stats import mannwhitneyu
from torchmetrics.functional.classification import multiclass_calibration_error, multiclass_confusion_matrix


def accuracy(correct: np.ndarray, selection: np.ndarray) -> float | None:
    """The share of True in ``correct[selection]`` (both [N] bool); None where nothing is selected (a bin with no
    image that large), which a report writes as JSON null and an empty CSV cell rather than NaN."""
    chosen = correct[selection]
    return float(chosen.mean()) if chosen.size else None


def softmax(logits: np.ndarray) -> np.ndarray:
    """Class probabilities [N, C] of logits [N, C]."""
    return _softmax(logits, axis=1)


def confusion_matrix(labels: np.ndarray, predicted: np.ndarray, num_classes: int) -> np.ndarray:
    """Counts [true, predicted]."""
    return multiclass_confusion_matrix(torch.as_tensor(predicted), torch.as_tensor(labels), num_classes).numpy()


def expected_calibration_error(probabilities: np.ndarray, labels: np.ndarray, bins: int = 15) -> float:
    """ECE of Guo et al. (2017), Eq. 3: over equal-width confidence bins, |accuracy - confidence| weighted by count."""
    value = multiclass_calibration_error(torch.as_tensor(probabilities, dtype=torch.float64), torch.as_tensor(labels),
                                         probabilities.shape[1], n_bins=bins, norm="l1")
    return float(value)


def novelty_scores(logits: np.ndarray) -> dict[str, np.ndarray]:
    """Scores that grow with novelty: 1 - max softmax (Hendrycks & Gimpel, 2017) and the
    energy -logsumexp(logits) (Liu et al., 2020)."""
    return {"max_softmax": 1.0 - softmax(logits).max(axis=1), "energy": -logsumexp(logits, axis=1)}


def auroc(known: np.ndarray, novel: np.ndarray) -> float:
    """Probability that a novel image scores above a known one (ties count half): U / (n_novel n_known)."""
    u = mannwhitneyu(np.asarray(novel, dtype=np.float64), np.asarray(known, dtype=np.float64), method="asymptotic")
    return float(u.statistic / (len(known) * len(novel)))


def rejection_at_recall(known: np.ndarray, novel: np.ndarray, recall: float = 0.95) -> float:
    """Fraction of novel images rejected by the threshold that keeps ``recall`` of the known images."""
    threshold = np.quantile(known, recall)
    return float((novel > threshold).mean())


def auroc_by_group(known: np.ndarray, novel: np.ndarray, groups: np.ndarray) -> dict[str, float]:
    """AUROC of each group of novel images (e.g. each held-out object) against all known images."""
    return {str(g): auroc(known, novel[groups == g]) for g in np.unique(groups)}
