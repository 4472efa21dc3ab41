"""Temperature scaling: one scalar per bin network that makes its softmax probabilities calibrated.

Guo, Pleiss, Sun and Weinberger (2017), "On calibration of modern neural networks", ICML,
section 4.2: divide the logits z by a temperature T > 0 fitted to minimise the negative
log-likelihood on held-out (validation) images. Accuracy is unchanged (argmax of z / T is
argmax of z); only the confidence moves. Each bin stores its T in
``RUN/bin<k>/calibration.json``; :func:`prlearn.learn.checkpoints.load_recognizer` applies
it inside the networks, so the ONNX export carries it too.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import logsumexp

from prlearn.errors import require
from prlearn.files import read_json
from prlearn.learn.run import calibration_path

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


def bin_temperature(run_dir: Path, bin_index: int) -> float:
    """Bin k's fitted softmax temperature (``RUN/bin<k>/calibration.json``), 1 when the bin
    has none; a value outside the range calibration fits (a damaged or crafted file) is a one-line error."""
    path = calibration_path(run_dir, bin_index)
    if not path.is_file():
        return 1.0
    value = read_json(path).get("temperature")
    lo, hi = (math.exp(t) for t in LOG_T_RANGE)
    require(isinstance(value, (int, float)) and not isinstance(value, bool) and lo * 0.999 <= value <= hi * 1.001,
            f"{path}: temperature must be a number in [{lo:.3g}, {hi:.3g}] (the range calibration fits), got {value!r}")
    return float(value)
