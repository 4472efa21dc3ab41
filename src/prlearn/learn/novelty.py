"""Novelty scores beyond the softmax: Mahalanobis distance to the nearest known class, and
any score referred to its own phase bin.

Mahalanobis: Lee et al. (2018), "A simple unified framework for detecting out-of-distribution samples
and adversarial attacks", NeurIPS: fit one Gaussian per class with a shared covariance to
a network's penultimate features on its training images; an image's novelty score is its
smallest squared Mahalanobis distance to a class mean. Unlike the softmax-based scores it
does not need the classifier to be right, only the features of known objects to cluster.

Per-bin reference (:class:`BinReference`): the networks of high-phase bins are less sure of
known objects than those of low-phase bins, so one threshold on a raw score rejects almost
nothing in bin 0 and many known images in bin 4. The phase angle is known, so each bin gets
its own: a score s of an image routed to bin k becomes F_k(s), the fraction of bin k's known
validation images that score below s (the empirical distribution function; a per-bin
false-alarm rate of 1 - F_k). Thresholding F_k at 0.95 keeps 95 % of each bin's known
images, and F_k is comparable between bins, so one AUROC pools them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from prlearn.errors import require


@dataclass(frozen=True)
class ClassGaussians:
    """Class means [C, D] and the shared precision matrix [D, D] of features."""

    means: np.ndarray
    precision: np.ndarray

    @classmethod
    def fit(cls, features: np.ndarray, labels: np.ndarray, num_classes: int, shrinkage: float = 1e-3) -> ClassGaussians:
        """Maximum-likelihood means and pooled covariance, shrunk by ``shrinkage`` x mean variance toward the identity."""
        present = np.unique(labels)
        require(len(present) == num_classes, f"novelty: features of {len(present)} of {num_classes} classes to fit")
        means = np.stack([features[labels == c].mean(axis=0) for c in range(num_classes)])
        centred = features - means[labels]
        cov = centred.T @ centred / len(features)
        cov += shrinkage * np.trace(cov) / len(cov) * np.eye(len(cov)) + 1e-12 * np.eye(len(cov))
        return cls(means, np.linalg.inv(cov))

    def score(self, features: np.ndarray) -> np.ndarray:
        """Smallest squared Mahalanobis distance to a class mean [N] (higher: more novel)."""
        diff = features[:, None, :] - self.means[None, :, :]
        return np.einsum("ncd,de,nce->nc", diff, self.precision, diff).min(axis=1)


def embed_all(net: torch.nn.Module, images: np.ndarray, batch_size: int = 512) -> np.ndarray:
    """Penultimate features [N, D] of images [N, 1, H, W] float32 (raw / 65535)."""
    with torch.no_grad():
        return np.concatenate([net.embed(torch.from_numpy(images[i:i + batch_size])).numpy()
                               for i in range(0, len(images), batch_size)])


@dataclass(frozen=True)
class BinReference:
    """Sorted scores of known (validation) images, one array per bin: turns raw scores into per-bin quantiles."""

    sorted_scores: tuple[np.ndarray, ...]

    @classmethod
    def fit(cls, scores: np.ndarray, bins: np.ndarray, num_bins: int) -> BinReference:
        """From scores [N] of known images and the bin [N] each was routed to (every bin needs some)."""
        empty = [k for k in range(num_bins) if not np.any(bins == k)]
        require(not empty, f"novelty: no known reference images in bin(s) {empty}")
        return cls(tuple(np.sort(scores[bins == k]) for k in range(num_bins)))

    def quantile_of(self, scores: np.ndarray, bins: np.ndarray) -> np.ndarray:
        """F_k(s) [N]: the fraction of bin k's reference scores below each score s (higher: more novel)."""
        out = np.zeros(len(scores))
        for k, ref in enumerate(self.sorted_scores):
            rows = bins == k
            out[rows] = np.searchsorted(ref, scores[rows], side="left") / len(ref)
        return out

    def thresholds(self, recall: float) -> list[float]:
        """Per bin, the raw score above which an image is called novel so that ``recall`` of known images pass."""
        return [float(np.quantile(ref, recall)) for ref in self.sorted_scores]
