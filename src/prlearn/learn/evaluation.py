"""Evaluate a trained run: accuracy per bin and sensor, per object, versus apparent extent,
calibration and novelty detection, into ``RUN/eval/``.

Three test sets, all rendered with other seeds than training (image seeds hash the split):
- the run dataset's ``test`` split (operational phase ranges, extents of the dataset), also
  scored by the lit blob's radius of gyration in the image (``accuracy_by_lit_radius``): how
  much of the object the sun lights and the camera resolves, which the apparent extent of
  the whole object does not say at high phase;
- ``<name>_extent``: test-only images with extents down to 2 px (``eval.extent_sweep``), for
  accuracy versus apparent size, the point where recognition becomes possible;
- ``<name>_novel``: test-only images of held-out objects (``prlearn.catalog.novel``), never
  trained on, scored by max-softmax, energy and the Mahalanobis distance of the bin
  network's features (``prlearn.learn.novelty``, fit on the bin's training images), and by
  max-softmax and energy referred to the image's bin (``*_per_bin``: the quantile among the
  bin's known validation images, :class:`prlearn.learn.novelty.BinReference`), whose per-bin
  thresholds at 95 % recall the report lists for use in flight;
- ``<name>_tracks`` and ``<name>_novel_tracks``: rendered tracks of known and held-out objects,
  each track's frames fused into one identity (``prlearn.learn.track_evaluation``).
Predictions come from the checkpoints (``source=checkpoint``) or the exported
``recognizer.onnx`` (``source=onnx``), each image routed by its phase angle; the
Mahalanobis score always uses the checkpoints' features (the ONNX graph outputs logits only).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import write_csv, write_json
from prlearn.geometry.phase import bin_for_phase
from prlearn.learn import metrics
from prlearn.learn.backends import OnnxBackend
from prlearn.learn.checkpoints import load_recognizer
from prlearn.learn.data import BinImages, load_bin
from prlearn.learn.novelty import BinReference, ClassGaussians, embed_all
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from prlearn.learn.robustness import SensorSweep, sweep_table
from prlearn.learn.run import eval_dir
from prlearn.learn.track_evaluation import TrackEval, evaluate_tracks
from prlearn.render.dataset import ensure_dataset
from prlearn.render.spec import DatasetSpec
from prlearn.render.store import StoredDataset
from prlearn.resources import peak_rss_mib
from prlearn.viz.recognition import (
    plot_accuracy_by_lit_radius,
    plot_accuracy_vs_extent,
    plot_confusion,
    plot_novelty,
    plot_sensor_sweep,
)

Predictor = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (images [N,1,H,W] float32, phase_deg [N]) -> logits


def torch_predictor(recognizer: PhaseBinnedRecognizer) -> Predictor:
    def predict(images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return recognizer(torch.from_numpy(images), torch.from_numpy(phase_deg)).numpy()
    return predict


def onnx_predictor(path: Path, threads: int | None = None, class_names: tuple[str, ...] | None = None) -> Predictor:
    """``recognizer.onnx`` in onnxruntime (:class:`prlearn.learn.backends.OnnxBackend`); ``class_names``: the classes
    its metadata must list, in that order (the run's), so that a graph of other objects, or of the same objects in
    another order, is refused rather than scored against the wrong labels."""
    backend = OnnxBackend.load(Path(path), threads)
    require(class_names is None or backend.class_names == tuple(class_names),
            f"{path}: a graph of the classes {list(backend.class_names)}, but the run's checkpoints know "
            f"{list(class_names or ())}; export the run again (scripts/export_onnx.py run_dir=RUN)")

    def predict(images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
        require(phase_deg.shape == (len(images),), f"phase_deg: shape {phase_deg.shape} for {len(images)} images; "
                "one phase angle per image (the graph would broadcast one angle over all)")
        return backend.logits(images, phase_deg.astype(np.float32))
    return predict


def onnx_routing(path: Path) -> str:
    """The routing an exported ``recognizer.onnx`` was built with (``"operational"`` when its metadata names none)."""
    import onnx

    require(Path(path).is_file(), f"{path}: no exported model; run scripts/export_onnx.py run_dir=RUN first")
    try:
        model = onnx.load(str(path), load_external_data=False)
        onnx.checker.check_model(model)  # an empty or cut file can parse as an empty model
    except Exception as exc:  # noqa: BLE001 (protobuf decoding fails in many ways)
        raise PrlearnError(f"{path}: not a readable ONNX file ({first_line(exc)}); "
                           "export it again with scripts/export_onnx.py") from None
    props = {p.key: p.value for p in model.metadata_props}
    return props.get("routing", "operational")


def predict_all(predict: Predictor, data: BinImages, batch_size: int, progress: bool, what: str) -> np.ndarray:
    """Logits [N, C] of every image of ``data``, in batches."""
    out = []
    for start in tqdm(range(0, len(data), batch_size), desc=what, disable=not progress, leave=False):
        rows = np.arange(start, min(start + batch_size, len(data)))
        out.append(predict(data.unit_images(rows), data.phase_deg[rows].astype(np.float32)))
    return np.concatenate(out)


@dataclass(frozen=True)
class EvalSettings:
    """What evaluating a run needs (its ``eval`` and ``data.sensors`` config, and its test sets).

    ``test``: the run's own dataset (its ``test`` split is used); ``extent``: the test-only
    extent sweep; ``novel``: test-only images of the held-out objects; ``sensor_sweep``: the
    test-only sweep dataset and its sensors (``prlearn.learn.robustness``), or None.
    """

    test: DatasetSpec
    extent: DatasetSpec
    novel: DatasetSpec
    sensors: tuple[str, ...]
    batch_size: int = 512
    extent_bin_px: float = 2.0
    mahalanobis_fit_images: int | None = 4000
    lit_radius_edges_px: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 5.0, 8.0)  # accuracy_by_lit_radius's ranges
    sensor_sweep: tuple[DatasetSpec, SensorSweep] | None = None  # its test-only dataset and sensors
    tracks: TrackEval | None = None  # the track sets and fusion settings (prlearn.learn.track_evaluation)

    def __post_init__(self) -> None:
        edges = np.asarray(self.lit_radius_edges_px, dtype=float)
        require(edges.ndim == 1 and len(edges) >= 1 and edges[0] >= 0 and np.all(np.diff(edges) > 0),
                f"eval.lit_radius_edges_px: need increasing radii >= 0 (pixels), got {list(self.lit_radius_edges_px)}")

    def render(self, progress: bool, overwrite: bool = False) -> dict[str, Path]:
        """The three test sets' folders, rendered on first use (``overwrite``: the test-only extent and novelty
        sets rendered again; never the run's own dataset, which it was trained on)."""
        own = {"test": ensure_dataset(self.test, progress)}
        return own | {key: ensure_dataset(getattr(self, key), progress, overwrite) for key in ("extent", "novel")}


def sensor_sweep_rows(predict: Predictor, settings: EvalSettings, names: tuple[str, ...], min_extent_px: float,
                      progress: bool, overwrite: bool = False) -> list[dict]:
    """Accuracy per swept sensor and bin (``prlearn.learn.robustness``) on the sweep's own test renders
    (``overwrite``: rendered again)."""
    spec, sweep = settings.sensor_sweep
    path = ensure_dataset(spec, progress, overwrite)
    correct, bins, large = {}, {}, {}
    for sensor in sweep.sensors():
        data = load_bin(path, None, "test", (sensor.name,), classes=names)
        logits = predict_all(predict, data, settings.batch_size, progress, f"sweep {sensor.name}")
        correct[sensor.name], bins[sensor.name] = logits.argmax(1) == data.labels, data.bins
        large[sensor.name] = data.extent_px >= min_extent_px
    return sweep_table(sweep, correct, bins, large)


def accuracy_by_bin(data: BinImages, correct: np.ndarray, min_extent: float) -> list[dict]:
    """Per sensor and bin: accuracy of all images and of those at least ``min_extent`` pixels across (None where a
    bin has none that large)."""
    rows = []
    for sensor in np.unique(data.sensors):
        for k in np.unique(data.bins):
            sel = (data.sensors == sensor) & (data.bins == k)
            large = sel & (data.extent_px >= min_extent)
            rows.append({"bin": int(k), "sensor": str(sensor), "accuracy": float(correct[sel].mean()),
                         "count": int(sel.sum()), f"accuracy_extent_ge_{min_extent:g}px": metrics.accuracy(correct, large),
                         f"count_extent_ge_{min_extent:g}px": int(large.sum())})
    return rows


def accuracy_by_object(data: BinImages, correct: np.ndarray) -> list[dict]:
    """Per object and sensor: accuracy and image count."""
    rows = []
    for name in dict.fromkeys(data.objects):
        for sensor in np.unique(data.sensors):
            sel = (data.objects == name) & (data.sensors == sensor)
            rows.append({"object": str(name), "sensor": str(sensor), "accuracy": float(correct[sel].mean()),
                         "count": int(sel.sum())})
    return rows


def lit_radius_px(recognizer: PhaseBinnedRecognizer, data: BinImages, batch_size: int) -> np.ndarray:
    """The lit blob's radius of gyration [N] (pixels) of every image of ``data``, as the networks' input
    normalisation measures it (``InputNormalization.lit_radius_px``; every bin network has the same one)."""
    normalize = recognizer.networks[0].normalize

    def radius(images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:  # the input alone: no autograd graph
        return normalize.lit_radius_px(torch.from_numpy(images)).numpy()[:, None]
    return predict_all(radius, data, batch_size, False, "lit radius")[:, 0]


def accuracy_by_lit_radius(data: BinImages, correct: np.ndarray, radius_px: np.ndarray, edges: tuple[float, ...],
                           min_extent: float) -> list[dict]:
    """Per bin and range [lo, hi) of the lit blob's radius of gyration (pixels; the last range open): accuracy, count
    and share of the bin's images, over the images at least ``min_extent`` pixels across (both sensors)."""
    rows, bounds = [], list(zip(edges, (*edges[1:], np.inf)))
    for k in np.unique(data.bins):
        in_bin = (data.bins == k) & (data.extent_px >= min_extent)
        for lo, hi in bounds:
            sel = in_bin & (radius_px >= lo) & (radius_px < hi)
            if sel.any():
                rows.append({"bin": int(k), "radius_lo_px": float(lo), "radius_hi_px": float(hi),
                             "accuracy": float(correct[sel].mean()), "count": int(sel.sum()),
                             "share": float(sel.sum() / in_bin.sum())})
    return rows


def _accuracy_by_extent(data: BinImages, correct: np.ndarray, width: float) -> list[dict]:
    edges = np.arange(np.floor(data.extent_px.min() / width) * width, data.extent_px.max() + width, width)
    rows = []
    for sensor in np.unique(data.sensors):
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (data.sensors == sensor) & (data.extent_px >= lo) & (data.extent_px < hi)
            if sel.any():
                rows.append({"sensor": str(sensor), "extent_lo_px": float(lo), "extent_hi_px": float(hi),
                             "accuracy": float(correct[sel].mean()), "count": int(sel.sum())})
    return rows


def mahalanobis_fit_images(dataset: Path, num_bins: int, sensors: tuple[str, ...], names: tuple[str, ...],
                           limit: int | None) -> dict[int, BinImages]:
    """Per bin, the images the Mahalanobis Gaussians are fit to: about ``limit`` (None: all) training images,
    every n-th view of each object, so every class keeps its share; the validation images of a dataset without
    a training split (a run trained on streamed views)."""
    store = StoredDataset.open(dataset)
    split = "train" if (store.manifest["split"] == "train").any() else "val"
    out = {}
    for k in range(num_bins):
        views = store.manifest.where(split, k)
        stride = 1 if not limit else max(1, -(-len(views) * len(sensors) // int(limit)))
        chosen = np.concatenate([np.flatnonzero(views["object"] == name)[::stride]
                                 for name in dict.fromkeys(views["object"])])
        out[k] = load_bin(store, k, split, sensors, manifest=views.select(chosen), classes=names)
    return out


def mahalanobis_scores(recognizer: PhaseBinnedRecognizer, train: dict[int, BinImages],
                       sets: list[BinImages]) -> list[np.ndarray]:
    """Per image of each set, the Mahalanobis novelty score under its bin network (fit on that bin's train split)."""
    out = [np.zeros(len(d)) for d in sets]
    for k, net in enumerate(recognizer.networks):
        fit = ClassGaussians.fit(embed_all(net, train[k].tensors()[0].numpy()), train[k].labels,
                                 len(recognizer.class_names))
        for data, scores in zip(sets, out):
            rows = np.flatnonzero(data.bins == k)
            if rows.size:
                scores[rows] = fit.score(embed_all(net, data.unit_images(rows)))
    return out


def logit_score_references(recognizer: PhaseBinnedRecognizer, predict: Predictor, dataset: Path,
                           sensors: tuple[str, ...], batch_size: int, progress: bool) -> dict[str, BinReference]:
    """Per softmax score (max-softmax, energy), its :class:`BinReference` from the dataset's known validation
    images whose phase lies in an operational range, each in the bin it is routed to."""
    val = load_bin(dataset, None, "val", sensors, classes=recognizer.class_names)
    val = val.subset(np.flatnonzero(bin_for_phase(val.phase_deg, recognizer.bins) >= 0))
    logits = predict_all(predict, val, batch_size, progress, "eval val")
    routed = recognizer.route(val.phase_deg)
    return {name: BinReference.fit(score, routed, len(recognizer.bins))
            for name, score in metrics.novelty_scores(logits).items()}


def per_bin_scores(references: dict[str, BinReference], logits: np.ndarray, routed: np.ndarray) -> dict:
    """``<score>_per_bin`` [N] of images with these logits, routed to these bins: each score's per-bin quantile."""
    return {f"{name}_per_bin": references[name].quantile_of(score, routed)
            for name, score in metrics.novelty_scores(logits).items()}


def _novelty(known_logits: np.ndarray, novel_logits: np.ndarray, known_extra: dict, novel_extra: dict,
             novel_objects: np.ndarray, known_correct: np.ndarray) -> dict:
    """AUROC, rejection at 95 % recall of known images, and AUROC per held-out object, for every score.

    ``auroc_correct_known`` compares the novel images with the correctly recognised known
    images only: misrecognised known images score about as unsure as novel ones, so the
    gap to ``auroc`` is the part of the overlap that misrecognition makes.
    """
    known = {**metrics.novelty_scores(known_logits), **known_extra}
    novel = {**metrics.novelty_scores(novel_logits), **novel_extra}
    return {name: {"auroc": metrics.auroc(known[name], novel[name]),
                   "auroc_correct_known": metrics.auroc(known[name][known_correct], novel[name]),
                   "rejected_at_95_recall": metrics.rejection_at_recall(known[name], novel[name], 0.95),
                   "auroc_by_object": metrics.auroc_by_group(known[name], novel[name], novel_objects)}
            for name in known}


def _novelty_table(novelty: dict) -> list[dict]:
    """Rows (score, object, auroc) of the per-object novelty AUROC, for ``novelty_by_object.csv``."""
    return [{"score": name, "object": obj, "auroc": value}
            for name, result in novelty.items() for obj, value in result["auroc_by_object"].items()]


#: ``predictions.csv``: every test image, the class the networks gave it and its calibrated probability.
PREDICTION_COLUMNS = ["image", "sensor", "object", "bin", "phase_deg", "predicted", "probability"]


def prediction_rows(data: BinImages, logits: np.ndarray, names: tuple[str, ...]) -> list[dict]:
    """One row per image of ``data``: its file, sensor, object, bin and phase angle, the most probable class and its
    calibrated softmax probability (empty for an image the networks gave no answer, NaN logits)."""
    probabilities = metrics.softmax(logits)
    answered = np.isfinite(logits).all(axis=1)
    best = np.where(answered, np.nan_to_num(probabilities, nan=-1.0).argmax(axis=1), 0)
    return [{"image": str(p), "sensor": str(s), "object": str(o), "bin": int(b), "phase_deg": float(g),
             "predicted": names[best[i]] if answered[i] else "",
             "probability": float(probabilities[i, best[i]]) if answered[i] else ""}
            for i, (p, s, o, b, g) in enumerate(zip(data.paths, data.sensors, data.objects, data.bins, data.phase_deg))]


def _write_tables(out: Path, tables: dict[str, list[dict]], confusion: np.ndarray, names: tuple[str, ...]) -> None:
    for name, rows in tables.items():
        write_csv(out / f"{name}.csv", rows, list(rows[0]))
    write_csv(out / "confusion.csv", [{"true": n, **{p: int(c) for p, c in zip(names, row)}}
                                      for n, row in zip(names, confusion)], ["true", *names])


def _figures(out: Path, confusion: np.ndarray, names: tuple[str, ...], tables: dict[str, list[dict]],
             known_logits: np.ndarray, novel_logits: np.ndarray) -> list[str]:
    energy_known = metrics.novelty_scores(known_logits)["energy"]
    energy_novel = metrics.novelty_scores(novel_logits)["energy"]
    return [str(plot_confusion(confusion, names, out / "confusion.png")),
            str(plot_accuracy_vs_extent(tables["accuracy_vs_extent"], out / "accuracy_vs_extent.png", len(names))),
            str(plot_accuracy_by_lit_radius(tables["accuracy_by_lit_radius"], out / "accuracy_by_lit_radius.png",
                                            len(names))),
            str(plot_novelty(energy_known, energy_novel, out / "novelty.png"))]


def _accuracy_tables(recognizer: PhaseBinnedRecognizer, data: dict[str, BinImages], correct: dict[str, np.ndarray],
                     settings: EvalSettings, min_extent_px: float) -> dict[str, list[dict]]:
    """The accuracy tables of the test and extent sets: by bin, object, extent and lit radius."""
    test = data["test"]
    lit = lit_radius_px(recognizer, test, settings.batch_size)
    return {"accuracy_by_bin": accuracy_by_bin(test, correct["test"], min_extent_px),
            "accuracy_by_object": accuracy_by_object(test, correct["test"]),
            "accuracy_vs_extent": _accuracy_by_extent(data["extent"], correct["extent"], settings.extent_bin_px),
            "accuracy_by_lit_radius": accuracy_by_lit_radius(test, correct["test"], lit,
                                                             settings.lit_radius_edges_px, min_extent_px)}


def _novelty_report(recognizer: PhaseBinnedRecognizer, predict: Predictor, sets: dict[str, Path],
                    data: dict[str, BinImages], logits: dict[str, np.ndarray], correct: np.ndarray,
                    settings: EvalSettings, progress: bool) -> tuple[dict, dict]:
    """Every novelty score's results (:func:`_novelty`: the known test images against the novel ones, the
    per-bin scores referred to the bins' own test-set images) and the report's ``novelty`` section, which adds
    the image counts and the energy thresholds at 95 % recall."""
    sensors, batch = settings.sensors, settings.batch_size
    train = mahalanobis_fit_images(sets["test"], len(recognizer.bins), sensors, recognizer.class_names,
                                   settings.mahalanobis_fit_images)
    known_m, novel_m = mahalanobis_scores(recognizer, train, [data["test"], data["novel"]])
    references = logit_score_references(recognizer, predict, sets["test"], sensors, batch, progress)
    routed = {key: recognizer.route(data[key].phase_deg) for key in ("test", "novel")}
    known_extra = {"mahalanobis": known_m, **per_bin_scores(references, logits["test"], routed["test"])}
    novel_extra = {"mahalanobis": novel_m, **per_bin_scores(references, logits["novel"], routed["novel"])}
    scores = _novelty(logits["test"], logits["novel"], known_extra, novel_extra, data["novel"].objects, correct)
    thresholds = references["energy"].thresholds(0.95)
    return scores, {"known_images": len(data["test"]), "novel_images": len(data["novel"]),
                    "novel_objects": sorted(set(data["novel"].objects)),
                    "energy_threshold_at_95_recall_by_bin": thresholds,
                    "energy_gate": {f"{name}_flagged": energy_gate_share(logits[key], routed[key], thresholds)
                                    for name, key in (("known", "test"), ("novel", "novel"))}, **scores}


def energy_gate_share(logits: np.ndarray, routed: np.ndarray, thresholds: list[float]) -> float:
    """The share of images that the per-bin energy gate calls novel (energy above the threshold of the bin each is
    routed to): what ``prlearn.Recognizer`` answers "unknown object" for."""
    energy = metrics.novelty_scores(logits)["energy"]
    return float(np.mean(energy > np.asarray(thresholds)[routed]))


def _track_report(recognizer: PhaseBinnedRecognizer, predict: Predictor, settings: EvalSettings, out: Path,
                  progress: bool, overwrite: bool) -> dict:
    """The ``tracks`` section (:func:`prlearn.learn.track_evaluation.evaluate_tracks`), every frame through
    ``predict`` and its lit radius measured by the recogniser's own input normalisation."""
    batch = settings.batch_size

    def logits_of(images: BinImages, what: str) -> np.ndarray:
        return predict_all(predict, images, batch, progress, what)

    def radius_of(images: BinImages, what: str) -> np.ndarray:
        return lit_radius_px(recognizer, images, batch)[:, None]

    return evaluate_tracks(logits_of, settings.tracks, recognizer.class_names, settings.sensors, out, progress,
                           radius_of, overwrite)


def _load_sets(sets: dict[str, Path], sensors: tuple[str, ...], names: tuple[str, ...]) -> dict[str, BinImages]:
    """The test split of every evaluation set, labelled by the run's classes; the known sets (test, extent)
    must hold the run's objects only."""
    data = {key: load_bin(path, None, "test", sensors, classes=names) for key, path in sets.items()}
    for key in ("test", "extent"):
        unknown = sorted(set(data[key].objects[data[key].labels < 0]))
        require(not unknown, f"{sets[key]}: objects {unknown} are not among the run's classes {list(names)}")
    return data


def evaluate_run(run_dir: str | Path, settings: EvalSettings, source: str = "checkpoint", progress: bool = True,
                 min_extent_px: float = 16.0, routing: str | None = None, overwrite: bool = False,
                 out: str | Path | None = None, members: tuple[str | Path, ...] = ()) -> dict:
    """Evaluate a run (see the module docstring); writes ``out`` (None: ``RUN/eval/``) and returns the report.

    ``routing`` applies to ``source=checkpoint`` (None: the run's); an ONNX model has its own.
    ``members``: other runs whose bin networks join the run's in a deep ensemble (``load_recognizer``), read
    from their checkpoints; the run's datasets score the ensemble, and the fusion fit, the novelty references and
    every figure of the report are the ensemble's.
    ``overwrite``: the test-only sets (extent, novelty, sensor sweep, tracks) are rendered again, as
    after their settings or the catalog changed; the run's own dataset never is.
    """
    run_dir, start = Path(run_dir), time.perf_counter()
    require(source in ("checkpoint", "onnx"), f"source: must be checkpoint or onnx, got {source!r}")
    require(not members or source == "checkpoint", "members: an ensemble is evaluated from its runs' checkpoints "
            "(source=checkpoint); RUN/onnx/recognizer.onnx is the run's own networks")
    recognizer = load_recognizer(run_dir, routing, members)
    predict = (torch_predictor(recognizer) if source == "checkpoint"
               else onnx_predictor(run_dir / "onnx" / "recognizer.onnx", class_names=recognizer.class_names))
    sets = settings.render(progress, overwrite)
    sensors, batch = settings.sensors, settings.batch_size
    names = recognizer.class_names
    data = _load_sets(sets, sensors, names)
    logits = {key: predict_all(predict, d, batch, progress, f"eval {key}") for key, d in data.items()}
    correct = {key: logits[key].argmax(1) == data[key].labels for key in ("test", "extent")}
    tables = _accuracy_tables(recognizer, data, correct, settings, min_extent_px)
    confusion = metrics.confusion_matrix(data["test"].labels, logits["test"].argmax(1), len(names))
    out = eval_dir(run_dir) if out is None else Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _write_tables(out, tables, confusion, names)
    write_csv(out / "predictions.csv", prediction_rows(data["test"], logits["test"], names), PREDICTION_COLUMNS)
    scores, novelty = _novelty_report(recognizer, predict, sets, data, logits, correct["test"], settings, progress)
    write_csv(out / "novelty_by_object.csv", _novelty_table(scores), ["score", "object", "auroc"])
    report = {
        "run_dir": str(run_dir), "members": [str(m) for m in members], "eval_dir": str(out), "source": source,
        "test_images": len(data["test"]), "class_names": list(names),
        "routing": recognizer.routing if source == "checkpoint" else onnx_routing(run_dir / "onnx" / "recognizer.onnx"),
        "accuracy": float(correct["test"].mean()),
        **tables,
        "expected_calibration_error": metrics.expected_calibration_error(metrics.softmax(logits["test"]),
                                                                         data["test"].labels),
        "temperatures": [float(net.temperature) for net in recognizer.networks],
        **({"member_temperatures": [[float(m.temperature) for m in net.members] for net in recognizer.networks]}
           if members else {}),
        "novelty": novelty,
        "figures": _figures(out, confusion, names, tables, logits["test"], logits["novel"]),
    }
    if settings.sensor_sweep is not None:
        rows = sensor_sweep_rows(predict, settings, names, min_extent_px, progress, overwrite)
        write_csv(out / "sensor_sweep.csv", rows, list(rows[0]))
        report["sensor_sweep"] = rows
        report["figures"].append(str(plot_sensor_sweep(rows, out / "sensor_sweep.png")))
    if settings.tracks is not None:
        report["tracks"] = _track_report(recognizer, predict, settings, out, progress, overwrite)
        report["figures"] += report["tracks"].pop("figures")
    report["resources"] = {"seconds": round(time.perf_counter() - start, 1), "peak_rss_mib": peak_rss_mib()}
    write_json(out / "report.json", report)
    return report
