"""Feature-space novelty scores: Mahalanobis distance to the nearest known class.

Lee et al. (2018), "A simple unified framework for detecting out-of-distribution samples
and adversarial attacks", NeurIPS: fit one Gaussian per class with a shared covariance to
a network's penultimate features on its training images; an image's novelty score is its
smallest squared Mahalanobis distance to a class mean. Unlike the softmax-based scores it
does not need the classifier to be right, only the features of known objects to cluster.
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
