"""Typed readers of what a training run's folder holds: its settings, its bins' files, and its evaluations.

Every module that reads a run (the recogniser's loader, the transfer and graph-recognition studies) reads it here,
so the files' keys are parsed in one place and a damaged or older file fails in one line naming it::

    run = Run.open("outputs/train/quick/RUN")      # RUN/config.yaml: phase bins, model config, dataset
    run.checkpoint(2)                              # RUN/bin2/checkpoints/best.ckpt
    run.temperature(2)                             # bin 2's softmax temperature (RUN/bin2/calibration.json)
    ev = run.evaluation()                          # RUN/eval (or run.evaluation("RUN/eval_6s"))
    ev.accuracy, ev.by_bin[0].accuracy_large       # the report's tables as dataclasses
    ev.novelty.energy_thresholds_by_bin            # the per-bin energy gate at 95 % recall of known images
    ev.fusion()                                    # the fitted track fusion (RUN/eval/track_fusion.json)

The folder layout is :mod:`prlearn.learn.run`'s. Loads no torch, Lightning, Hydra, Mitsuba or matplotlib (NumPy,
SciPy, PyYAML and OpenCV's file helpers), so an ONNX-only deployment reads a run's evaluation too.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path

from prlearn.errors import PrlearnError, first_line, require
from prlearn.files import read_json
from prlearn.geometry.phase import PhaseBin, bins_from_config
from prlearn.learn.calibration import bin_temperature
from prlearn.learn.fusion import FittedFusion
from prlearn.learn.run import checkpoint_path, done_path, eval_dir, load_run_config

REPORT = "report.json"
TRACK_FUSION = "track_fusion.json"


def _rows(cls, rows, where: str, rename: dict[str, str] | None = None) -> tuple:
    """Report rows (a list of mappings) as ``cls`` instances; keys ``cls`` has no field for are ignored (a report
    may carry more than a reader needs), a missing one is a one-line error naming ``where``."""
    require(isinstance(rows, list), f"{where}: must be a list of rows, got {type(rows).__name__}")
    names = [f.name for f in fields(cls)]
    out = []
    for i, row in enumerate(rows):
        require(isinstance(row, dict), f"{where}[{i}]: must be a mapping")
        row = {(rename or {}).get(k, k): v for k, v in row.items()}
        missing = [n for n in names if n not in row]
        require(not missing, f"{where}[{i}]: missing {missing}; evaluate the run again (scripts/evaluate.py)")
        out.append(cls(**{n: row[n] for n in names}))
    return tuple(out)


def _get(report: dict, key: str, where: Path):
    require(key in report, f"{where}: no {key!r}; evaluate the run again (scripts/evaluate.py)")
    return report[key]


@dataclass(frozen=True)
class BinAccuracy:
    """Accuracy of one phase bin and sensor on the run's test split; ``accuracy_large`` over the images at least
    ``large_px`` across (None where the bin has none)."""

    bin: int
    sensor: str
    accuracy: float
    count: int
    accuracy_large: float | None
    count_large: int


@dataclass(frozen=True)
class ObjectAccuracy:
    object: str
    sensor: str
    accuracy: float
    count: int


@dataclass(frozen=True)
class ExtentAccuracy:
    """Accuracy over the extent sweep's images whose apparent extent lies in [extent_lo_px, extent_hi_px)."""

    sensor: str
    extent_lo_px: float
    extent_hi_px: float
    accuracy: float
    count: int


@dataclass(frozen=True)
class LitRadiusAccuracy:
    """Accuracy of one bin's large test images whose lit blob's radius of gyration lies in [radius_lo_px, radius_hi_px)."""

    bin: int
    radius_lo_px: float
    radius_hi_px: float
    accuracy: float
    count: int
    share: float


@dataclass(frozen=True)
class NoveltyScore:
    """One novelty score's separation of the known test images from the held-out objects' images."""

    auroc: float
    auroc_correct_known: float
    rejected_at_95_recall: float
    auroc_by_object: dict


@dataclass(frozen=True)
class Novelty:
    """The report's ``novelty`` section: the energy gate per bin (an image whose energy -logsumexp(z) lies above its
    bin's threshold is called novel; 95 % of known validation images pass) and every score's results."""

    known_images: int
    novel_images: int
    novel_objects: tuple[str, ...]
    energy_thresholds_by_bin: tuple[float, ...]
    scores: dict[str, NoveltyScore]
    known_flagged: float | None = None  # share of the known test images the gate calls novel (None: older report)
    novel_flagged: float | None = None  # share of the held-out objects' images it calls novel


@dataclass(frozen=True)
class SweepAccuracy:
    """Accuracy under one swept sensor setting, per bin (``bin`` None: all bins)."""

    sensor: str
    parameter: str
    value: float | None
    psf_sigma_px: float
    read_noise_e: float
    peak_fraction: float
    bin: int | None
    accuracy: float
    accuracy_large: float | None
    count: int


@dataclass(frozen=True)
class TrackDecision:
    """The sequential decision on the known test tracks: stop when the fused posterior reaches ``threshold``."""

    threshold: float
    decided_share: float
    error_rate_of_decisions: float | None
    median_frames: float | None
    p90_frames: float | None


@dataclass(frozen=True)
class TrackResults:
    """The report's ``tracks`` section: fused accuracy after n = 1 .. frames (``accuracy_by_frames["all"]`` and per
    bin), the decision, and track novelty after ``frames_reported`` frames."""

    frames: int
    frames_reported: int
    known_tracks: int
    novel_tracks: int
    accuracy_single_frame: float
    accuracy_by_frames: dict
    ece: float
    decision: TrackDecision
    novelty_score: str
    novelty_auroc: float
    novel_rejected_at_95_recall: float


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of a run (``scripts/evaluate.py``: ``RUN/eval`` or its ``out=`` folder), typed."""

    path: Path
    source: str
    routing: str
    test_images: int
    accuracy: float
    expected_calibration_error: float
    temperatures: tuple[float, ...]
    large_px: float  # the extent from which an image counts as large in ``by_bin``
    by_bin: tuple[BinAccuracy, ...]
    by_object: tuple[ObjectAccuracy, ...]
    vs_extent: tuple[ExtentAccuracy, ...]
    by_lit_radius: tuple[LitRadiusAccuracy, ...]
    novelty: Novelty
    sensor_sweep: tuple[SweepAccuracy, ...] = ()
    tracks: TrackResults | None = None
    report: dict = field(default_factory=dict, repr=False)  # the whole report.json, for keys not typed here

    @classmethod
    def open(cls, folder: str | Path) -> Evaluation:
        """The evaluation in ``folder`` (its ``report.json``); a one-line error names a missing or damaged report."""
        folder = Path(folder)
        path = folder / REPORT
        require(path.is_file(), f"{folder}: no {REPORT}; evaluate the run first (scripts/evaluate.py run_dir=RUN)")
        report = read_json(path)
        by_bin = _get(report, "accuracy_by_bin", path)
        require(isinstance(by_bin, list) and by_bin and isinstance(by_bin[0], dict),
                f"{path}: accuracy_by_bin must be a non-empty list of rows")
        large = next((k for k in by_bin[0] if k.startswith("accuracy_extent_ge_")), None)
        require(large is not None, f"{path}: accuracy_by_bin has no accuracy_extent_ge_* column")
        size = large.removeprefix("accuracy_extent_ge_")
        novelty = _get(report, "novelty", path)
        require(isinstance(novelty, dict), f"{path}: novelty must be a mapping")
        try:
            return cls(
                path=folder, source=str(report.get("source", "checkpoint")), routing=str(report.get("routing", "blend")),
                test_images=int(_get(report, "test_images", path)), accuracy=float(_get(report, "accuracy", path)),
                expected_calibration_error=float(_get(report, "expected_calibration_error", path)),
                temperatures=tuple(float(t) for t in _get(report, "temperatures", path)),
                large_px=float(size.removesuffix("px")),
                by_bin=_rows(BinAccuracy, by_bin, f"{path}: accuracy_by_bin",
                             {large: "accuracy_large", f"count_extent_ge_{size}": "count_large"}),
                by_object=_rows(ObjectAccuracy, _get(report, "accuracy_by_object", path), f"{path}: accuracy_by_object"),
                vs_extent=_rows(ExtentAccuracy, _get(report, "accuracy_vs_extent", path), f"{path}: accuracy_vs_extent"),
                by_lit_radius=_rows(LitRadiusAccuracy, report.get("accuracy_by_lit_radius", []),
                                    f"{path}: accuracy_by_lit_radius"),
                novelty=_novelty(novelty, path),
                sensor_sweep=_rows(SweepAccuracy, [{**r, "bin": None if r.get("bin") == "all" else r.get("bin")}
                                                   for r in report.get("sensor_sweep", [])], f"{path}: sensor_sweep"),
                tracks=_tracks(report["tracks"], path) if report.get("tracks") else None,
                report=report)
        except (TypeError, ValueError) as exc:
            raise PrlearnError(f"{path}: a value of the wrong type ({first_line(exc)}); evaluate the run again") from None

    @classmethod
    def find(cls, folder: str | Path) -> Evaluation:
        """The evaluation in ``folder``, or, when ``folder`` is a run, its own (``RUN/eval``)."""
        folder = Path(folder)
        return cls.open(folder if (folder / REPORT).is_file() or not (folder / "config.yaml").is_file()
                        else eval_dir(folder))

    def fusion(self) -> FittedFusion | None:
        """The track fusion this evaluation fitted (``track_fusion.json``), or None when it evaluated no tracks."""
        path = self.path / TRACK_FUSION
        return FittedFusion.read(path) if path.is_file() else None

    def accuracy_of(self, obj: str, sensor: str) -> float | None:
        """The test accuracy of one object under one sensor (None when the evaluation has no such row)."""
        return next((r.accuracy for r in self.by_object if r.object == obj and r.sensor == sensor), None)


def _novelty(section: dict, path: Path) -> Novelty:
    where = f"{path}: novelty"
    thresholds = section.get("energy_threshold_at_95_recall_by_bin")
    require(isinstance(thresholds, list) and thresholds, f"{where}: no energy_threshold_at_95_recall_by_bin")
    names = [f.name for f in fields(NoveltyScore)]
    scores = {k: NoveltyScore(**{n: v[n] for n in names}) for k, v in section.items()
              if isinstance(v, dict) and all(n in v for n in names)}
    gate = section.get("energy_gate") or {}
    return Novelty(int(section.get("known_images", 0)), int(section.get("novel_images", 0)),
                   tuple(section.get("novel_objects", ())), tuple(float(t) for t in thresholds), scores,
                   gate.get("known_flagged"), gate.get("novel_flagged"))


def _tracks(section: dict, path: Path) -> TrackResults:
    where = f"{path}: tracks"
    require(isinstance(section, dict), f"{where}: must be a mapping")
    decision = _rows(TrackDecision, [section.get("decision", {})], f"{where}.decision")[0]
    return _rows(TrackResults, [{**section, "decision": decision}], where)[0]


@dataclass(frozen=True)
class Run:
    """A training run's folder (``prlearn.learn.run``): its config, phase bins and per-bin files."""

    path: Path
    config: dict
    bins: tuple[PhaseBin, ...]

    @classmethod
    def open(cls, path: str | Path) -> Run:
        """The run in ``path``; a one-line error when it is not a run folder or its ``config.yaml`` is damaged."""
        path = Path(path)
        require(path.is_dir(), f"run: {path} is not a folder")
        config = load_run_config(path)
        return cls(path, config, bins_from_config(config["bins"]))

    @property
    def model_config(self) -> dict:
        """The ``model`` group the run trained (``prlearn.learn.model.ModelConfig``'s fields)."""
        return dict(self.config.get("model") or {})

    @property
    def routing(self) -> str:
        return str(self.config.get("routing", "blend"))

    def checkpoint(self, bin_index: int, which: str = "best") -> Path:
        return checkpoint_path(self.path, bin_index, which)

    @property
    def finished_bins(self) -> tuple[int, ...]:
        """The bins whose training finished (``done.json``)."""
        return tuple(k for k in range(len(self.bins)) if done_path(self.path, k).is_file())

    def temperature(self, bin_index: int) -> float:
        """Bin k's softmax temperature (:func:`bin_temperature`)."""
        return bin_temperature(self.path, bin_index)

    @property
    def evaluation_path(self) -> Path:
        """Where ``scripts/evaluate.py`` writes the run's own evaluation (``RUN/eval``)."""
        return eval_dir(self.path)

    def evaluation(self, folder: str | Path | None = None) -> Evaluation:
        """The run's evaluation in ``folder`` (None: ``RUN/eval``)."""
        return Evaluation.open(self.evaluation_path if folder is None else folder)

    @property
    def onnx_path(self) -> Path:
        """Where ``scripts/export_onnx.py`` writes the run's combined model."""
        return self.path / "onnx" / "recognizer.onnx"
