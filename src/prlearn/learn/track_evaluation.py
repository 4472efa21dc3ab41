"""Recognition over image sequences: a run's networks on rendered tracks, fused per track.

Two test-only track datasets (``prlearn.render.tracks``), rendered with seeds that no other
dataset uses: ``<name>_tracks`` of the run's known objects (its ``val`` tracks fit the fusion's
correlation, its ``test`` tracks are scored) and ``<name>_novel_tracks`` of the held-out objects.
Every frame goes through the recogniser as a single image does (routed by its phase angle,
temperature-scaled per bin); :mod:`prlearn.learn.fusion` fuses each track. Each sensor setting
gives its own tracks (one camera per track).

Reported (``RUN/eval/report.json`` key ``tracks``): accuracy after n = 1 .. frames per bin and
overall; the calibration error (ECE) of the fused posterior after ``frames_reported`` frames,
plain summing and corrected; the frames a sequential decision needs at the chosen error rate;
track-level novelty AUROC and the share of novel tracks rejected at 95 % recall of known tracks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from prlearn.errors import require
from prlearn.files import atomic_writer, write_csv, write_json
from prlearn.learn import metrics
from prlearn.learn.data import BinImages, load_bin
from prlearn.learn.fusion import (
    MODELS,
    TRACK_SCORES,
    FittedFusion,
    NoveltyGate,
    TrackFusion,
    fit_correlation,
    track_nll,
)
from prlearn.learn.model import RESOLVED_LIT_RADIUS_PX
from prlearn.learn.novelty import BinReference
from prlearn.render.dataset import ensure_dataset
from prlearn.render.spec import DatasetSpec
from prlearn.render.store import StoredDataset
from prlearn.viz.recognition import plot_track_accuracy, plot_track_posteriors

#: Track novelty scores: the fusion's, raw and referred to the track's bin.
NOVELTY_SCORES = tuple(f"{s}{suffix}" for s in TRACK_SCORES for suffix in ("", "_per_bin"))


@dataclass(frozen=True)
class TrackEvalConfig:
    """The ``tracks`` group: the rendered track sets and the fusion's evaluation.

    ``name``: the track datasets' name after the run dataset's (another name keeps track sets of
    other settings beside these). ``tracks_per_object_per_bin`` known tracks per object and bin,
    ``val_fraction`` of them to fit the correlation; ``novel_tracks_per_object_per_bin`` per
    held-out object and bin. The motion keys are :class:`prlearn.render.tracks.TrackSampling`'s.
    ``error_rate``: the sequential decision stops when the posterior reaches 1 - error_rate.
    ``frames_reported``: the track length of the headline ECE and novelty figures.
    """

    enabled: bool = True
    name: str = "tracks"  # the track datasets are <dataset>_<name> and <dataset>_novel_<name>
    tracks_per_object_per_bin: int = 20
    val_fraction: float = 0.3
    novel_tracks_per_object_per_bin: int = 10
    frames: int = 20
    frame_interval_s: float = 1.0
    spin_rate_deg_s: tuple[float, float] = (0.5, 5.0)
    extent_growth: tuple[float, float] = (1.0, 1.5)
    phase_rate_deg_s: float = 0.1
    seed: int = 5005
    novel_seed: int = 6006
    error_rate: float = 0.01
    frames_reported: int = 10
    novelty_score: str = "energy_per_bin"  # the headline score: the best single-frame score (docs/recognition.md)

    def __post_init__(self) -> None:
        require(self.tracks_per_object_per_bin >= 2,
                f"tracks.tracks_per_object_per_bin: must be >= 2 (validation and test), got "
                f"{self.tracks_per_object_per_bin}")
        require(0 < self.val_fraction < 1, f"tracks.val_fraction: must be in (0, 1), got {self.val_fraction}")
        require(self.novel_tracks_per_object_per_bin >= 1,
                f"tracks.novel_tracks_per_object_per_bin: must be >= 1, got {self.novel_tracks_per_object_per_bin}")
        require(0 < self.error_rate < 1, f"tracks.error_rate: must be in (0, 1), got {self.error_rate}")
        require(self.novelty_score in NOVELTY_SCORES,
                f"tracks.novelty_score: must be one of {NOVELTY_SCORES}, got {self.novelty_score!r}")
        require(1 <= self.frames_reported <= self.frames,
                f"tracks.frames_reported: must be in 1..tracks.frames ({self.frames}), got {self.frames_reported}")


@dataclass(frozen=True)
class TrackEval:
    """What evaluating a run on tracks needs: the two track datasets and the settings."""

    known: DatasetSpec
    novel: DatasetSpec
    config: TrackEvalConfig


@dataclass(frozen=True)
class TrackLogits:
    """Per-frame logits of K tracks [K, T, C], with each track's class (-1: novel), bin, object, sensor, first
    frame's apparent extent (px) and spin rate (deg/s)."""

    logits: np.ndarray
    labels: np.ndarray
    bins: np.ndarray
    objects: np.ndarray
    sensors: np.ndarray
    extent_px: np.ndarray
    spin_rate_deg_s: np.ndarray

    def __len__(self) -> int:
        return len(self.labels)

    def subset(self, rows: np.ndarray) -> TrackLogits:
        """The tracks selected by ``rows`` (a boolean mask [K] or indices)."""
        return TrackLogits(*(getattr(self, f.name)[rows] for f in fields(self)))


TRACK_FIELDS = tuple(f.name for f in fields(TrackLogits))


#: Logits [N, C] of every item of a set of images; the string names the set for a progress bar.
FrameLogits = Callable[[BinImages, str], np.ndarray]


@dataclass(frozen=True)
class TrackFrames:
    """Every frame of a track dataset's split, read once (``images``, sensor-major as :func:`load_bin` gives them)
    with the manifest's track columns item for item, so several per-frame functions run on one read."""

    images: BinImages
    track: np.ndarray
    frame: np.ndarray
    spin_rate_deg_s: np.ndarray
    what: str  # names the set for a progress bar


def load_track_frames(path: Path, split: str, sensors: tuple[str, ...], classes: tuple[str, ...]) -> TrackFrames:
    """The frames of a track dataset's ``split`` (held in RAM when they fit, ``load_bin``'s ``auto``)."""
    store = StoredDataset.open(path)
    require("track" in store.manifest, f"{path}: not a track dataset (no 'track' column)")
    rows = store.manifest.where(split)
    images = load_bin(store, None, split, sensors, classes=classes)
    track, frame, spin = (np.tile(rows[c], len(sensors)) for c in ("track", "frame", "spin_rate_deg_s"))
    return TrackFrames(images, track, frame, spin, f"tracks {path.name} {split}")


def track_logits(logits_of: FrameLogits, frames: TrackFrames) -> TrackLogits:
    """Every frame through ``logits_of``, regrouped as tracks in frame order."""
    data = frames.images
    flat = logits_of(data, frames.what)
    order = np.lexsort((frames.frame, frames.track, data.bins, data.objects, data.sensors))  # tracks contiguous
    length = int(frames.frame.max()) + 1
    require(len(order) % length == 0, f"{frames.what}: tracks of unequal length")
    heads = order[::length]
    return TrackLogits(flat[order].reshape(len(heads), length, -1), data.labels[heads], data.bins[heads],
                       data.objects[heads], data.sensors[heads], data.extent_px[heads], frames.spin_rate_deg_s[heads])


def save_track_logits(path: Path, sets: dict[str, TrackLogits]) -> None:
    """Every set's per-frame logits [K, T, C] and per-track columns in one ``.npz`` (``<set>_logits``, ...),
    so other fusion rules can be tried on a run without running its networks again."""
    arrays = {f"{name}_{field}": getattr(tracks, field) for name, tracks in sets.items() for field in TRACK_FIELDS}
    with atomic_writer(path, "wb") as f:
        np.savez_compressed(f, **arrays)


def load_track_logits(path: Path) -> dict[str, TrackLogits]:
    """The sets :func:`save_track_logits` wrote."""
    with np.load(path) as data:
        names = sorted({key.split("_", 1)[0] for key in data.files})
        return {name: TrackLogits(*(data[f"{name}_{f}"] for f in TRACK_FIELDS)) for name in names}


def accuracy_by_frames(fusion: TrackFusion, tracks: TrackLogits) -> dict[str, list[float]]:
    """Accuracy of the fused posterior's most probable class after n = 1 .. T frames, per bin and overall
    (the correction scales the summed evidence, so it changes the confidence, not the most probable class)."""
    correct = fusion.posterior(tracks.logits).argmax(axis=-1) == tracks.labels[:, None]
    out = {"all": correct.mean(axis=0).tolist()}
    for k in np.unique(tracks.bins):
        out[str(int(k))] = correct[tracks.bins == k].mean(axis=0).tolist()
    return out


#: The columns of ``tracks_accuracy_by_frames.csv``.
BY_FRAMES_COLUMNS = ["bin", "frames", "accuracy"]


def by_frames_rows(by_frames: dict[str, list[float]]) -> list[dict]:
    """:func:`accuracy_by_frames` as table rows (bin, frames fused, accuracy), ``bin`` "all" first."""
    return [{"bin": k, "frames": i + 1, "accuracy": a} for k, values in by_frames.items() for i, a in enumerate(values)]


def accuracy_by_motion(fusion: TrackFusion, tracks: TrackLogits, frames: int) -> dict[str, list[dict]]:
    """Accuracy of single frames and of ``frames`` fused, by the track's first-frame extent and by its spin rate:
    what limits a track (small images; slow spin, so the same view frame after frame)."""
    fused = fusion.posterior(tracks.logits)[:, frames - 1].argmax(axis=-1) == tracks.labels
    single = (tracks.logits.argmax(axis=-1) == tracks.labels[:, None]).mean(axis=1)
    out = {}
    for key, values, edges in (("extent_px", tracks.extent_px, (0, 12, 16, 24, 32, np.inf)),
                               ("spin_rate_deg_s", tracks.spin_rate_deg_s, (0, 1, 2, 3, 4, np.inf))):
        rows = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (values >= lo) & (values < hi)
            if sel.any():
                rows.append({f"{key}_lo": float(lo), f"{key}_hi": float(hi), "tracks": int(sel.sum()),
                             "accuracy_single_frame": float(single[sel].mean()),
                             f"accuracy_{frames}_frames": float(fused[sel].mean())})
        out[key] = rows
    return out


def accuracy_by_lit_radius(fusion: TrackFusion, tracks: TrackLogits, radius_px: np.ndarray, frames: int,
                           resolved_px: float = RESOLVED_LIT_RADIUS_PX) -> list[dict]:
    """Per bin: accuracy after ``frames`` fused frames of the tracks whose median lit radius (px) over those frames,
    ``radius_px`` [K, T], is at least ``resolved_px`` and of the rest (a glint stays a glint from frame to frame)."""
    fused = fusion.posterior(tracks.logits)[:, frames - 1].argmax(axis=-1) == tracks.labels
    resolved = np.median(radius_px[:, :frames], axis=1) >= resolved_px
    rows = []
    for k in np.unique(tracks.bins):
        for side in (True, False):
            sel = (tracks.bins == k) & (resolved == side)
            if sel.any():
                rows.append({"bin": int(k), "resolved": bool(side), "tracks": int(sel.sum()),
                             f"accuracy_{frames}_frames": float(fused[sel].mean())})
    return rows


def calibration(fusion: TrackFusion, tracks: TrackLogits, frames: int) -> float:
    """ECE of the fused posterior after ``frames`` frames."""
    return metrics.expected_calibration_error(fusion.posterior(tracks.logits)[:, frames - 1], tracks.labels)


def frames_to_decision(fusion: TrackFusion, tracks: TrackLogits, error_rate: float) -> dict:
    """The sequential decision at threshold 1 - ``error_rate`` on every track: frames needed (count per n,
    median, 90th percentile), the share that never reaches it, and the error rate of the decisions made."""
    post = fusion.posterior(tracks.logits)
    peak = post.max(axis=-1)
    reached = peak >= 1.0 - error_rate
    decided = reached.any(axis=1)
    first = np.where(decided, reached.argmax(axis=1), post.shape[1] - 1)
    label = post[np.arange(len(post)), first].argmax(axis=-1)
    n = first[decided] + 1
    return {"threshold": 1.0 - error_rate, "decided_share": float(decided.mean()),
            "error_rate_of_decisions": float((label[decided] != tracks.labels[decided]).mean()) if decided.any()
            else None,
            "median_frames": float(np.median(n)) if n.size else None,
            "p90_frames": float(np.quantile(n, 0.9)) if n.size else None,
            "count_by_frames": np.bincount(n, minlength=post.shape[1] + 1)[1:].tolist()}


def novelty(fusion: TrackFusion, val: TrackLogits, known: TrackLogits, novel: TrackLogits, frames: int) -> dict:
    """Track novelty after ``frames`` frames: AUROC and rejection at 95 % recall of known tracks per score,
    raw and referred to the track's bin (``<score>_per_bin``: the quantile among the bin's validation tracks)."""
    scores = {}
    for name, tracks in (("val", val), ("known", known), ("novel", novel)):
        scores[name] = {k: v[:, frames - 1] for k, v in fusion.novelty(tracks.logits).items()}
    num_bins = int(max(val.bins.max(), known.bins.max(), novel.bins.max())) + 1
    for score in list(scores["val"]):
        reference = BinReference.fit(scores["val"][score], val.bins, num_bins)
        for name, tracks in (("known", known), ("novel", novel)):
            scores[name][f"{score}_per_bin"] = reference.quantile_of(scores[name][score], tracks.bins)
    return {score: {"auroc": metrics.auroc(scores["known"][score], scores["novel"][score]),
                    "rejected_at_95_recall": metrics.rejection_at_recall(scores["known"][score],
                                                                         scores["novel"][score], 0.95),
                    "auroc_by_object": metrics.auroc_by_group(scores["known"][score], scores["novel"][score],
                                                              novel.objects)}
            for score in scores["known"]}


def fit_fusion(val: TrackLogits) -> tuple[TrackFusion, dict]:
    """The correlation model and rho with the lowest validation NLL, and every model's fit for the report."""
    fits = {model: fit_correlation(val.logits, val.labels, model) for model in MODELS}
    nll = {model: track_nll(f, val.logits, val.labels) for model, f in fits.items()}
    best = min(nll, key=nll.get)
    return fits[best], {model: {"correlation": fits[model].correlation, "val_nll": nll[model]} for model in MODELS}


def evaluate_tracks(logits_of: FrameLogits, settings: TrackEval, classes: tuple[str, ...], sensors: tuple[str, ...],
                    out: Path, progress: bool, radius_of: FrameLogits | None = None, overwrite: bool = False) -> dict:
    """Render (or reuse) the track sets, fuse, and write ``out/tracks_*.csv``, figures and
    ``out/track_fusion.json`` (the fitted fusion and per-bin novelty thresholds, for use in flight);
    returns the ``tracks`` entry of the report. ``radius_of``: each image's lit radius (px) as a column [N, 1],
    for ``accuracy_by_lit_radius`` (absent without it); ``overwrite``: the track sets rendered again."""
    config = settings.config
    paths = {key: ensure_dataset(getattr(settings, key), progress, overwrite) for key in ("known", "novel")}
    val = track_logits(logits_of, load_track_frames(paths["known"], "val", sensors, classes))
    test_frames = load_track_frames(paths["known"], "test", sensors, classes)
    known = track_logits(logits_of, test_frames)
    novel = track_logits(logits_of, load_track_frames(paths["novel"], "test", sensors, classes))
    fusion, fits = fit_fusion(val)
    plain = TrackFusion(0.0, "independent")
    n = config.frames_reported
    by_frames = accuracy_by_frames(fusion, known)
    novelty_result = novelty(fusion, val, known, novel, n)
    headline = config.novelty_score
    report = {
        "frames": config.frames, "frames_reported": n, "known_tracks": len(known), "novel_tracks": len(novel),
        "val_tracks": len(val), "fusion": {"model": fusion.model, "correlation": fusion.correlation, "fits": fits},
        "accuracy_by_frames": by_frames,
        "accuracy_single_frame": float((known.logits[:, 0].argmax(-1) == known.labels).mean()),
        "accuracy_by_motion": accuracy_by_motion(fusion, known, n),
        "ece": calibration(fusion, known, n), "ece_plain_sum": calibration(plain, known, n),
        "ece_by_frames": [calibration(fusion, known, k) for k in range(1, config.frames + 1)],
        "decision": frames_to_decision(fusion, known, config.error_rate),
        "novelty_score": headline, "novelty_auroc": novelty_result[headline]["auroc"],
        "novel_rejected_at_95_recall": novelty_result[headline]["rejected_at_95_recall"],
        "novelty": novelty_result,
    }
    if radius_of is not None:
        radius = track_logits(radius_of, test_frames).logits[..., 0]
        report["accuracy_by_lit_radius"] = accuracy_by_lit_radius(fusion, known, radius, n)
    _write_outputs(out, report, fusion, val, known, novel)
    return report


def _write_outputs(out: Path, report: dict, fusion: TrackFusion, val: TrackLogits, known: TrackLogits,
                   novel: TrackLogits) -> None:
    save_track_logits(out / "track_logits.npz", {"val": val, "test": known, "novel": novel})
    write_csv(out / "tracks_accuracy_by_frames.csv", by_frames_rows(report["accuracy_by_frames"]), BY_FRAMES_COLUMNS)
    score = report["novelty_score"].removesuffix("_per_bin")
    val_scores = fusion.novelty(val.logits)[score][:, report["frames_reported"] - 1]
    num_bins = int(val.bins.max()) + 1
    gate = NoveltyGate(score, tuple(BinReference.fit(val_scores, val.bins, num_bins).thresholds(0.95)),
                       report["frames_reported"])
    write_json(out / "track_fusion.json", FittedFusion(fusion, report["decision"]["threshold"], gate).as_dict())
    report["figures"] = [str(plot_track_accuracy(report["accuracy_by_frames"], out / "tracks_accuracy.png")),
                         str(plot_track_posteriors(fusion.posterior(known.logits), known.labels, known.bins,
                                                   fusion.posterior(novel.logits), out / "tracks_posteriors.png"))]
