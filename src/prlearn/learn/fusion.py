"""Track fusion: one identity for a track of frames from per-frame calibrated logits, a sequential
decision, and track-level novelty.

NumPy and SciPy only (no torch): the logits may come from :class:`prlearn.learn.PhaseBinnedRecognizer`
or from ``recognizer.onnx``; either routes each frame to its bin network by its phase angle and
applies the bin's temperature, so every frame's softmax p_t is calibrated on its own.

Posterior after n frames, with a uniform prior over the C known classes::

    log P_n(c) = w(n) sum_{t <= n} log p_t(c) - log Z_n,        w(n) = n_eff(n) / n

Plain summing (w = 1, naive Bayes) treats the frames as independent evidence; a track's frames
are not (the same faces at nearly the same attitude, the same extent and phase), so it
overstates the evidence. The correction tempers the sum to the effective number of
independent frames n_eff, in one of two correlation models of the per-frame log-likelihoods
(the variance of a mean of n correlated terms; Kish, "Survey Sampling", 1965, for the first):

- ``equicorrelated``: every pair of frames correlated rho, n_eff = n / (1 + (n - 1) rho);
- ``ar1``: frames i, j correlated rho^|i - j| (evidence decorrelates as the object turns),
  n_eff = n / (1 + 2 sum_{k=1}^{n-1} (1 - k/n) rho^k);
- ``independent``: n_eff = n.

Under either model n identical frames (rho = 1) count as one. rho is fitted on held-out tracks
of known objects by minimising the negative log-likelihood of the true class under P_n over
every prefix n (:func:`fit_correlation`), in the spirit of temperature scaling (Guo et al.,
2017); docs/recognition.md reports the fitted values and the calibration they give.

Track novelty (higher: more novel), per prefix n: ``energy``, the mean per-frame energy
-logsumexp(z_t) (Liu et al., 2020); ``posterior``, 1 - max_c P_n(c); ``track_nll``,
-(1/n) max_c sum_t log p_t(c), the mean negative log-likelihood of the frames under the single
known class that explains them best, which is large when the frames of an unknown object
scatter over several classes even if each frame alone looks confident.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from prlearn.errors import PrlearnError, first_line, require

MODELS = ("equicorrelated", "ar1", "independent")
#: The track novelty scores of :meth:`TrackFusion.novelty`.
TRACK_SCORES = ("energy", "posterior", "track_nll")


def logsumexp(z: np.ndarray) -> np.ndarray:
    """log sum_c exp(z_c) over the last axis, shifted by the maximum so no term overflows.

    In NumPy rather than ``scipy.special``: on one frame's 14 logits SciPy's version (array-API
    dispatch around the same sums) takes about 20 times as long, more than the rest of a frame's
    fusion in flight (docs/recognition.md).
    """
    m = z.max(axis=-1, keepdims=True)
    return (m + np.log(np.exp(z - m).sum(axis=-1, keepdims=True)))[..., 0]


def log_softmax(z: np.ndarray) -> np.ndarray:
    """log softmax over the last axis."""
    return z - logsumexp(z)[..., None]


def check_logits(logits: np.ndarray) -> np.ndarray:
    """Logits [..., T, C] as float64, with one-line errors for an empty track or a non-finite frame.

    ``recognizer.onnx`` gives NaN logits for a frame whose phase angle is outside every bin.
    """
    z = np.asarray(logits, dtype=np.float64)
    require(z.ndim >= 2, f"logits: need [frames, classes] per track, got shape {z.shape}")
    require(z.shape[-2] >= 1 and z.shape[-1] >= 2,
            f"logits: an empty track or fewer than 2 classes (shape {z.shape}); a track needs at least one frame")
    bad = np.argwhere(~np.isfinite(z).all(axis=-1))
    if bad.size:
        raise PrlearnError(f"logits: frame {int(bad[0][-1])} is not finite (NaN or inf; recognizer.onnx gives NaN "
                           "for a phase angle outside every bin)")
    return z


def effective_frames(n: np.ndarray, correlation: float, model: str = "equicorrelated") -> np.ndarray:
    """n_eff(n) of the module docstring for frame counts ``n`` >= 1."""
    require(model in MODELS, f"fusion.model: must be one of {MODELS}, got {model!r}")
    require(0.0 <= correlation <= 1.0, f"fusion.correlation: must be in [0, 1], got {correlation}")
    n = np.asarray(n, dtype=np.float64)
    if model == "independent":
        return n
    if model == "equicorrelated":
        return n / (1.0 + (n - 1.0) * correlation)
    # n sum_{k<n} (1 - k/n) rho^k = sum_{m=1}^{n-1} G_m with G_m = sum_{k=1}^m rho^k: two running sums, O(max n)
    partial = np.cumsum(correlation ** np.arange(1, int(n.max()), dtype=np.float64))
    lagged = np.concatenate([[0.0], np.cumsum(partial)])  # lagged[n - 1] = sum_{m=1}^{n-1} G_m
    return n / (1.0 + 2.0 * lagged[n.astype(np.int64) - 1] / n)


@dataclass(frozen=True)
class Decision:
    """A sequential decision on one track: the class, its posterior, the frames used, and whether the
    threshold was reached (False: stopped after ``max_frames`` below it)."""

    label: int
    confidence: float
    frames: int
    confident: bool


@dataclass(frozen=True)
class TrackFusion:
    """Fuses a track's per-frame logits (see the module docstring): ``correlation`` rho in [0, 1] under
    ``model``; rho = 0 (or ``independent``) is plain summing of log-probabilities."""

    correlation: float = 0.0
    model: str = "equicorrelated"

    def __post_init__(self) -> None:
        effective_frames(np.ones(1), self.correlation, self.model)  # the one-line errors for bad settings

    def weights(self, frames: int) -> np.ndarray:
        """w(n) = n_eff(n) / n for n = 1 .. frames."""
        n = np.arange(1, frames + 1, dtype=np.float64)
        return effective_frames(n, self.correlation, self.model) / n

    def log_posterior(self, logits: np.ndarray) -> np.ndarray:
        """log P_n(c) [..., T, C] after each prefix n = 1 .. T of tracks' logits [..., T, C]."""
        z = check_logits(logits)
        evidence = np.cumsum(log_softmax(z), axis=-2) * self.weights(z.shape[-2])[:, None]
        return log_softmax(evidence)

    def posterior(self, logits: np.ndarray) -> np.ndarray:
        """P_n(c) [..., T, C] after each prefix of tracks' logits [..., T, C]."""
        return np.exp(self.log_posterior(logits))

    def decide(self, logits: np.ndarray, threshold: float = 0.99, max_frames: int | None = None) -> Decision:
        """Stop at the first frame whose posterior maximum reaches ``threshold``, or after ``max_frames``
        (None: the whole track), and name the most probable class there."""
        require(0.0 < threshold <= 1.0, f"fusion.threshold: must be in (0, 1], got {threshold}")
        post = self.posterior(logits)
        require(post.ndim == 2, f"logits: decide takes one track [frames, classes], got shape {post.shape}")
        last = post.shape[0] if max_frames is None else min(int(max_frames), post.shape[0])
        require(last >= 1, f"fusion.max_frames: must be >= 1, got {max_frames}")
        reached = np.flatnonzero(post[:last].max(axis=1) >= threshold)
        n = int(reached[0]) + 1 if reached.size else last
        return Decision(int(post[n - 1].argmax()), float(post[n - 1].max()), n, bool(reached.size))

    def novelty(self, logits: np.ndarray) -> dict[str, np.ndarray]:
        """Track novelty scores [..., T] after each prefix (module docstring; higher: more novel)."""
        z = check_logits(logits)
        n = np.arange(1, z.shape[-2] + 1, dtype=np.float64)
        energy = np.cumsum(-logsumexp(z), axis=-1) / n
        nll = -np.cumsum(log_softmax(z), axis=-2).max(axis=-1) / n
        return {"energy": energy, "posterior": 1.0 - self.posterior(z).max(axis=-1), "track_nll": nll}

    def start(self) -> FusedTrack:
        """An empty running track for frame-by-frame use in flight (:class:`FusedTrack`)."""
        return FusedTrack(self)


class FusedTrack:
    """A track fused frame by frame: ``update(logits)`` adds one frame and returns the posterior [C].

    Holds the running sum of log p_t, the frame count and a table of w(n): O(C) work and memory
    per frame, a dozen small NumPy operations (``scripts/bench_fusion.py`` measures it against
    the recogniser's inference of that frame).
    """

    def __init__(self, fusion: TrackFusion):
        self.fusion = fusion
        self.frames = 0
        self._evidence: np.ndarray | None = None
        self._energy = 0.0
        self._weights = fusion.weights(64)

    def update(self, logits: np.ndarray) -> np.ndarray:
        """The posterior [C] after adding one frame's logits [C] (a one-line error for a non-finite frame)."""
        z = np.asarray(logits, dtype=np.float64)
        if z.ndim != 1 or not np.isfinite(z).all():
            check_logits(z[None] if z.ndim == 1 else z)  # names what is wrong
            require(False, f"logits: update takes one frame's logits [classes], got shape {z.shape}")
        lse = logsumexp(z)
        log_p = z - lse
        self._evidence = log_p if self._evidence is None else self._evidence + log_p
        self._energy -= float(lse)
        self.frames += 1
        if self.frames > len(self._weights):
            self._weights = self.fusion.weights(2 * self.frames)
        return self.posterior

    @property
    def posterior(self) -> np.ndarray:
        """P_n(c) [C] after the frames added so far."""
        require(self._evidence is not None, "track: no frame yet (call update with a frame's logits first)")
        e = self._weights[self.frames - 1] * self._evidence
        p = np.exp(e - e.max())
        return p / p.sum()

    @property
    def novelty(self) -> dict[str, float]:
        """The track novelty scores after the frames added so far (:meth:`TrackFusion.novelty`'s last entry)."""
        posterior = self.posterior
        return {"energy": self._energy / self.frames, "posterior": float(1.0 - posterior.max()),
                "track_nll": float(-self._evidence.max() / self.frames)}


@dataclass(frozen=True)
class NoveltyGate:
    """A track is called novel when its ``score`` (:meth:`TrackFusion.novelty`) after ``frames`` frames lies above
    the threshold of the bin it is routed to (fitted at 95 % recall of known validation tracks)."""

    score: str
    thresholds_by_bin: tuple[float, ...]
    frames: int

    def flags(self, fusion: TrackFusion, logits: np.ndarray, bins: np.ndarray) -> np.ndarray:
        """Whether each of K tracks (logits [K, T, C], bins [K]) is called novel, its first ``frames`` frames fused."""
        require(self.frames <= logits.shape[1], f"novelty gate: fitted after {self.frames} frames, the tracks have "
                f"{logits.shape[1]}")
        require(0 <= int(bins.min()) and int(bins.max()) < len(self.thresholds_by_bin),
                f"novelty gate: thresholds for {len(self.thresholds_by_bin)} bins, tracks of bins {sorted(set(bins.tolist()))}")
        score = fusion.novelty(logits)[self.score][:, self.frames - 1]
        return score > np.asarray(self.thresholds_by_bin)[bins]

    def is_novel(self, novelty: dict[str, float], bin_index: int) -> bool:
        """For one running track (:attr:`FusedTrack.novelty`) routed to ``bin_index``."""
        return bool(novelty[self.score] > self.thresholds_by_bin[bin_index])


@dataclass(frozen=True)
class FittedFusion:
    """What an evaluation fits for use in flight (``RUN/eval/track_fusion.json``, written by
    :func:`prlearn.learn.track_evaluation.evaluate_tracks`): the fusion, the posterior at which a track is decided,
    and the novelty gate."""

    fusion: TrackFusion
    threshold: float
    gate: NoveltyGate

    @classmethod
    def read(cls, path: str | Path) -> FittedFusion:
        """The fit in ``path``; one-line errors for a missing, damaged or older file."""
        path = Path(path)
        require(path.is_file(), f"{path}: missing; evaluate the run with its tracks first (scripts/evaluate.py), "
                "which fits the fusion on its own validation tracks")
        try:
            fit = json.loads(path.read_text())
        except (OSError, ValueError) as exc:  # not prlearn.files.read_json: that module loads OpenCV, this one NumPy only
            raise PrlearnError(f"{path}: not a fitted fusion ({first_line(exc)})") from None
        return cls.from_dict(fit, str(path))

    @classmethod
    def from_dict(cls, fit: dict, where: str) -> FittedFusion:
        """The fit as :meth:`as_dict` (and ``track_fusion.json``) holds it; one-line errors name ``where``."""
        require(isinstance(fit, dict), f"{where}: not a fitted fusion (a JSON {type(fit).__name__}, not an object)")
        keys = ("model", "correlation", "threshold", "novelty_score", "novelty_threshold_at_95_recall_by_bin", "frames")
        missing = [k for k in keys if k not in fit]
        require(not missing, f"{where}: missing {missing}; evaluate the run again (scripts/evaluate.py)")
        try:
            return cls(TrackFusion(float(fit["correlation"]), fit["model"]), float(fit["threshold"]),
                       NoveltyGate(fit["novelty_score"], tuple(float(t) for t in fit["novelty_threshold_at_95_recall_by_bin"]),
                                   int(fit["frames"])))
        except (TypeError, ValueError) as exc:
            raise PrlearnError(f"{where}: a value of the wrong type ({first_line(exc)})") from None

    def as_dict(self) -> dict:
        """The fit as ``track_fusion.json`` stores it."""
        return {"model": self.fusion.model, "correlation": self.fusion.correlation, "threshold": self.threshold,
                "novelty_score": self.gate.score, "frames": self.gate.frames,
                "novelty_threshold_at_95_recall_by_bin": list(self.gate.thresholds_by_bin)}


def track_nll(fusion: TrackFusion, logits: np.ndarray, labels: np.ndarray) -> float:
    """Mean negative log-likelihood of the true class [K] under P_n over every track [K, T, C] and prefix n."""
    log_post = fusion.log_posterior(logits)
    return float(-np.take_along_axis(log_post, labels[:, None, None], axis=-1).mean())


def fit_correlation(logits: np.ndarray, labels: np.ndarray, model: str = "equicorrelated") -> TrackFusion:
    """The :class:`TrackFusion` of ``model`` whose rho in [0, 1] minimises :func:`track_nll` on held-out tracks
    of known objects: logits [K, T, C] (calibrated per frame) and true classes [K]."""
    z = check_logits(logits)
    labels = np.asarray(labels)
    require(z.ndim == 3 and len(labels) == len(z) and len(z) > 0,
            f"fusion: fitting needs tracks' logits [K, T, C] and K labels, got {z.shape} and {labels.shape}")
    require(labels.min() >= 0 and labels.max() < z.shape[-1], "fusion: labels must index the known classes")
    if model == "independent":
        return TrackFusion(0.0, model)
    result = minimize_scalar(lambda r: track_nll(TrackFusion(float(r), model), z, labels), bounds=(0.0, 1.0),
                             method="bounded", options={"xatol": 1e-4})
    return TrackFusion(float(result.x), model)
