"""Temperature scaling: one scalar per bin network that makes its softmax probabilities calibrated.

Guo, Pleiss, Sun and Weinberger (2017), "On calibration of modern neural networks", ICML,
section 4.2: divide the logits z by a temperature T > 0 fitted to minimise the negative
log-likelihood on held-out (validation) images. Accuracy is unchanged (argmax of z / T is
argmax of z); only the confidence moves. Each bin stores its T in
``RUN/bin<k>/calibration.json``; :func:`prlearn.learn.checkpoints.load_recognizer` applies
it inside the networks, so the ONNX export carries it too.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import logsumexp

from prlearn.errors import require

#: Search range of log T: T from 1/20 to 20.
LOG_T_RANGE = (-3.0, 3.0)


def nll(logits: np.ndarray, labels: np.ndarray, temperature: float = 1.0) -> float:
    """Mean negative log-likelihood of ``labels`` [N] under softmax(logits [N, C] / temperature)."""
    z = logits / temperature
    return float((logsumexp(z, axis=1) - z[np.arange(len(z)), labels]).mean())


def fit_temperature(logits: np.ndarray, labels: np.ndarray) -> float:
    """The T in [1/20, 20] minimising :func:`nll` on validation logits [N, C] and labels [N]."""
    require(len(logits) == len(labels) and len(labels) > 0, "calibration: needs validation logits and labels")
    result = minimize_scalar(lambda s: nll(logits, labels, float(np.exp(s))), bounds=LOG_T_RANGE, method="bounded",
                             options={"xatol": 1e-4})
    return float(np.exp(result.x))
