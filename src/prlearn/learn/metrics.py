"""Classification metrics on logits: accuracy by group, confusion, calibration, novelty scores.

Plain numpy on [N, C] logits and [N] integer labels; no framework state.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata


def softmax(logits: np.ndarray) -> np.ndarray:
    z = logits - logits.max(axis=1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)


def confusion_matrix(labels: np.ndarray, predicted: np.ndarray, num_classes: int) -> np.ndarray:
    """Counts [true, predicted]."""
    return np.bincount(labels * num_classes + predicted, minlength=num_classes**2).reshape(num_classes, num_classes)


def expected_calibration_error(probabilities: np.ndarray, labels: np.ndarray, bins: int = 15) -> float:
    """ECE of Guo et al. (2017), Eq. 3: sum over equal-width confidence bins of |accuracy - confidence| weighted by count."""
    confidence = probabilities.max(axis=1)
    correct = probabilities.argmax(axis=1) == labels
    edges = np.linspace(0.0, 1.0, bins + 1)
    which = np.clip(np.digitize(confidence, edges[1:-1]), 0, bins - 1)
    ece = 0.0
    for b in range(bins):
        inside = which == b
        if inside.any():
            ece += inside.mean() * abs(correct[inside].mean() - confidence[inside].mean())
    return float(ece)


def novelty_scores(logits: np.ndarray) -> dict[str, np.ndarray]:
    """Scores that grow with novelty: 1 - max softmax (Hendrycks & Gimpel, 2017) and the
    energy -logsumexp(logits) (Liu et al., 2020)."""
    m = logits.max(axis=1)
    energy = -(m + np.log(np.exp(logits - m[:, None]).sum(axis=1)))
    return {"max_softmax": 1.0 - softmax(logits).max(axis=1), "energy": energy}


def auroc(known: np.ndarray, novel: np.ndarray) -> float:
    """Probability that a novel image scores above a known one (ties count half): the ROC area (Mann-Whitney U)."""
    ranks = rankdata(np.concatenate([known, novel]))  # ties get their average rank
    n_known, n_novel = len(known), len(novel)
    return float((ranks[n_known:].sum() - n_novel * (n_novel + 1) / 2) / (n_known * n_novel))


def rejection_at_recall(known: np.ndarray, novel: np.ndarray, recall: float = 0.95) -> float:
    """Fraction of novel images rejected by the threshold that keeps ``recall`` of the known images."""
    threshold = np.quantile(known, recall)
    return float((novel > threshold).mean())


def auroc_by_group(known: np.ndarray, novel: np.ndarray, groups: np.ndarray) -> dict[str, float]:
    """AUROC of each group of novel images (e.g. each held-out object) against all known images."""
    return {str(g): auroc(known, novel[groups == g]) for g in np.unique(groups)}


def grouped_accuracy(correct: np.ndarray, groups: np.ndarray) -> dict:
    """Accuracy and count per group value."""
    return {str(g): {"accuracy": float(correct[groups == g].mean()), "count": int((groups == g).sum())}
            for g in np.unique(groups)}
