"""A trained run on renders of other meshes of its own objects: how far recognition carries beyond its catalog.

The meshes come from a user catalog whose entries replace built-ins by name (for example the
real shape models of objects the run learned procedurally), so each image keeps its object's
label. They are rendered like the run's dataset (camera, sensors, bins, extents) into a
test-only dataset, and the run's recogniser is scored on them: accuracy per bin and object,
the share of images its energy score flags as novel at the threshold that keeps 95 % of
the run's own validation images (``prlearn.learn.novelty.BinReference``, per routed bin), and
which classes each object is taken for (``taken_for``: where the other meshes look like other
objects of the catalog rather than like their own). Optionally also tracks of the other meshes
(:func:`evaluate_track_transfer`), fused as the run's own evaluation fuses its tracks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from prlearn.errors import require
from prlearn.learn import metrics
from prlearn.learn.data import load_bin
from prlearn.learn.evaluation import (
    accuracy_by_bin,
    accuracy_by_object,
    logit_score_references,
    predict_all,
    torch_predictor,
)
from prlearn.learn.fusion import NoveltyGate, TrackFusion
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from prlearn.learn.track_evaluation import (
    accuracy_by_frames,
    frames_to_decision,
    load_track_frames,
    save_track_logits,
    track_logits,
)
from prlearn.render.dataset import ensure_dataset
from prlearn.render.spec import DatasetSpec

#: Known-image recall at which the energy threshold is set.
RECALL = 0.95
#: How many of the classes an object is taken for ``taken_for`` lists, most frequent first.
TAKEN_FOR = 3


def taken_for(objects: np.ndarray, predicted: np.ndarray, class_names: tuple[str, ...],
              top: int = TAKEN_FOR) -> list[dict]:
    """Per object: the ``top`` classes its images [N] are predicted as (``predicted``: class indices [N]), most
    frequent first, with counts and shares of the object's images (its own class among them when it is)."""
    rows = []
    for name in dict.fromkeys(objects):
        counts = np.bincount(predicted[objects == name], minlength=len(class_names))
        for k in np.argsort(-counts, kind="stable")[:top]:
            if counts[k]:
                rows.append({"object": str(name), "taken_for": class_names[k], "count": int(counts[k]),
                             "share": float(counts[k] / counts.sum())})
    return rows


def evaluate_transfer(recognizer: PhaseBinnedRecognizer, spec: DatasetSpec, reference: DatasetSpec,
                      sensors: tuple[str, ...], batch_size: int = 512, min_extent_px: float = 16.0, progress: bool = True,
                      overwrite: bool = False) -> dict:
    """Score a run's ``recognizer`` on ``spec``'s test images (rendered on first use; ``overwrite``: rendered again,
    as after the catalog file was edited); ``reference``: the run's own dataset.

    Returns accuracy overall, by bin (``accuracy_by_bin``), by object and by object x bin,
    ``flagged_novel`` (share of images above the run's energy threshold), overall and by object, and
    ``taken_for`` (:func:`taken_for`).
    """
    names, predict = recognizer.class_names, torch_predictor(recognizer)
    data = load_bin(ensure_dataset(spec, progress, overwrite), None, "test", sensors, classes=names)
    unknown = sorted(set(data.objects[data.labels < 0]))
    require(not unknown, f"{spec.path}: objects {unknown} are not among the run's classes {list(names)}")
    logits = predict_all(predict, data, batch_size, progress, "transfer")
    correct = logits.argmax(1) == data.labels
    energy = logit_score_references(recognizer, predict, reference.path, sensors, batch_size, progress)["energy"]
    flagged = energy.quantile_of(metrics.novelty_scores(logits)["energy"], recognizer.route(data.phase_deg)) > RECALL
    objects = list(dict.fromkeys(data.objects))
    return {
        "images": len(data), "accuracy": float(correct.mean()), "flagged_novel": float(flagged.mean()),
        "accuracy_by_bin": accuracy_by_bin(data, correct, min_extent_px),
        "accuracy_by_object": accuracy_by_object(data, correct),
        "by_object_and_bin": [{"object": str(o), "bin": int(k), "accuracy": float(correct[sel].mean()),
                               "flagged_novel": float(flagged[sel].mean()), "count": int(sel.sum())}
                              for o in objects for k in np.unique(data.bins)
                              if (sel := (data.objects == o) & (data.bins == k)).any()],
        "taken_for": taken_for(data.objects, logits.argmax(1), names),
    }


def evaluate_track_transfer(recognizer: PhaseBinnedRecognizer, spec: DatasetSpec, sensors: tuple[str, ...],
                            fusion: TrackFusion, gate: NoveltyGate, frames: int, error_rate: float, out: Path,
                            batch_size: int = 512, progress: bool = True, overwrite: bool = False) -> dict:
    """Score the run on ``spec``'s test tracks (rendered on first use) with the run's own ``fusion`` and track
    novelty ``gate`` (:class:`prlearn.learn.fusion.FittedFusion`); the per-frame logits go to
    ``out/track_logits.npz`` (set ``test``, :func:`~prlearn.learn.track_evaluation.save_track_logits`).

    Returns ``accuracy_by_frames`` (after 1 .. T frames, per bin and overall; the fusion's correlation correction
    changes the confidence, not the most probable class), accuracy per object after one frame and after
    ``frames``, the share the gate calls novel, overall and per object, and the sequential ``decision`` at
    posterior 1 - ``error_rate`` (:func:`prlearn.learn.track_evaluation.frames_to_decision`) over all tracks and
    (``decision_not_flagged``) over those the gate lets pass.
    """
    names, predict = recognizer.class_names, torch_predictor(recognizer)
    tracks = track_logits(lambda data, what: predict_all(predict, data, batch_size, progress, what),
                          load_track_frames(ensure_dataset(spec, progress, overwrite), "test", sensors, names))
    unknown = sorted(set(tracks.objects[tracks.labels < 0]))
    require(not unknown, f"{spec.path}: objects {unknown} are not among the run's classes {list(names)}")
    require(frames <= tracks.logits.shape[1], f"tracks.frames_reported: {frames} is more than the tracks' "
            f"{tracks.logits.shape[1]} frames")
    save_track_logits(out / "track_logits.npz", {"test": tracks})
    flagged = gate.flags(fusion, tracks.logits, tracks.bins)
    single = tracks.logits[:, 0].argmax(-1) == tracks.labels
    fused = fusion.posterior(tracks.logits)[:, frames - 1].argmax(-1) == tracks.labels
    return {
        "tracks": len(tracks), "frames": int(tracks.logits.shape[1]), "frames_reported": frames,
        "fusion": {"model": fusion.model, "correlation": fusion.correlation}, "novelty_score": gate.score,
        "accuracy_by_frames": accuracy_by_frames(fusion, tracks), "flagged_novel": float(flagged.mean()),
        "accuracy_by_object": [{"object": str(o), "tracks": int(sel.sum()), "accuracy_single_frame":
                                float(single[sel].mean()), f"accuracy_{frames}_frames": float(fused[sel].mean()),
                                "flagged_novel": float(flagged[sel].mean())}
                               for o in dict.fromkeys(tracks.objects) if (sel := tracks.objects == o).any()],
        "decision": frames_to_decision(fusion, tracks, error_rate),
        "decision_not_flagged": frames_to_decision(fusion, tracks.subset(~flagged), error_rate) if (~flagged).any()
        else None,
    }
