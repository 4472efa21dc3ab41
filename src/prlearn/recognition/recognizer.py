"""The door a user walks through: "which object is this, or is it unknown", for one image or a batch.

    from prlearn import Recognizer
    recognizer = Recognizer.load("outputs/train/quick/RUN")      # or "RUN/onnx/recognizer.onnx" (onnxruntime alone)
    answer = recognizer.recognize(image, phase_deg=64.0)         # image [H, W]: uint16 as stored, or float in [0, 1]
    answer.name, answer.probability, answer.novel, answer.reason  # name None: blank, unknown, ... (``reason`` says)
    answers = recognizer.recognize(images, phase_deg)            # [N, H, W] and [N]: a list, one answer per image

Each image goes to the network(s) of its phase bin (seed 000 section 3.2; ``prlearn.learn.recognizer``), whose
temperature-scaled softmax gives calibrated probabilities over the known classes (Guo et al., 2017). An image is
then called novel (an object the run does not know) when its energy E = -logsumexp(z) (Liu et al., 2020) lies above
its bin's threshold, fitted by ``scripts/evaluate.py`` so that 95 % of known validation images pass
(``report.json``: ``novelty.energy_threshold_at_95_recall_by_bin``). Images that cannot be answered get no name and
a ``reason``: ``"non-finite"`` (a NaN or inf pixel), ``"out of range"`` (a float pixel outside [0, 1]), ``"phase
outside every bin"``, ``"blank"`` (nothing above the background: an empty, constant or saturated frame, or sky
noise alone) and ``"unknown object"`` (the energy gate).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from prlearn.errors import PrlearnError, require
from prlearn.files import read_json
from prlearn.geometry.phase import PhaseBin, bin_for_phase
from prlearn.learn.backends import OnnxBackend, TorchBackend
from prlearn.learn.fusion import FittedFusion, log_softmax, logsumexp
from prlearn.render.store import to_unit
from prlearn.runs import Evaluation, Run

log = logging.getLogger(__name__)

#: The ``reason`` of an image without an answer; the first four mean the networks gave no probabilities.
NON_FINITE, OUT_OF_RANGE, OUTSIDE_BINS, BLANK, UNKNOWN = (
    "non-finite", "out of range", "phase outside every bin", "blank", "unknown object")
NO_EVIDENCE = (NON_FINITE, OUT_OF_RANGE, OUTSIDE_BINS, BLANK)
BACKENDS = ("torch", "onnx")
#: The combined graph scripts/export_onnx.py writes into an export folder.
ONNX_NAME = "recognizer.onnx"


@dataclass(frozen=True)
class Recognition:
    """The answer for one image.

    ``name``: the most probable known object, or None when there is no answer (``reason`` says why);
    ``probability``: its calibrated probability; ``probabilities`` [C] over ``class_names`` (NaN when the networks
    gave none); ``novel``: the bin's energy gate called it an unknown object; ``bin``: the phase bin it was routed
    to (None outside every bin); ``energy``: -logsumexp of the calibrated logits ``logits`` [C].
    """

    name: str | None
    probability: float
    probabilities: np.ndarray = field(repr=False)
    novel: bool
    bin: int | None
    reason: str | None
    energy: float
    logits: np.ndarray = field(repr=False)
    class_names: tuple[str, ...] = field(repr=False)

    @property
    def best(self) -> str | None:
        """The most probable known class whatever the gates say (None when the networks gave no probabilities)."""
        return None if self.reason in NO_EVIDENCE else self.class_names[int(np.argmax(self.probabilities))]


def check_dtype(dtype: np.dtype, where: str = "images") -> None:
    """A one-line error unless ``dtype`` is the stored convention's: uint16 as stored, or floating point in [0, 1]."""
    require(_is_uint16(dtype) or np.issubdtype(dtype, np.floating),
            f"{where}: dtype {dtype} is not the stored convention (uint16 as stored, or float in [0, 1])")


def _is_uint16(dtype: np.dtype) -> bool:
    return dtype.kind == "u" and dtype.itemsize == 2  # either byte order (FITS data is big-endian)


def unit_images(images, image_size: tuple[int, int] | None = None) -> tuple[np.ndarray, bool]:
    """Images in the stored convention as float32 [N, 1, H, W] in [0, 1], and whether one image was given.

    Takes [H, W] (one image), [N, H, W] or [N, 1, H, W]; uint16 as stored (divided by 65535) or floating point
    already in [0, 1]. ``image_size``: the (H, W) the networks need (None: any).
    """
    x = np.asarray(images)
    check_dtype(x.dtype)
    single = x.ndim == 2
    require(not (x.ndim == 3 and x.shape[-1] in (3, 4) and x.shape[0] > 4),
            f"images: shape {x.shape} looks like one colour image [H, W, {x.shape[-1]}]; give greyscale frames [H, W]")
    if x.ndim in (2, 3):
        x = x.reshape(-1, 1, *x.shape[-2:])
    require(x.ndim == 4 and x.shape[1] == 1 and min(x.shape[-2:], default=0) >= 2,
            f"images: shape {np.shape(images)}; need one image [H, W], or [N, H, W] or [N, 1, H, W] (greyscale)")
    if image_size is not None and tuple(x.shape[-2:]) != tuple(image_size):
        raise PrlearnError(f"images: {x.shape[-2]} x {x.shape[-1]} px, but this model takes {image_size[0]} x "
                           f"{image_size[1]} (the exported graph's fixed size); load the run folder instead, whose "
                           "networks take any size")
    unit = to_unit(x) if _is_uint16(x.dtype) else x.astype(np.float32, copy=False)
    return np.ascontiguousarray(unit), single


def phase_angles(phase_deg, count: int) -> np.ndarray:
    """One phase angle (degrees) per image as float32 [count]; a one-line error when the counts differ."""
    require(phase_deg is not None, "phase_deg: missing; give the phase angle of each image (degrees)")
    try:
        g = np.asarray(phase_deg, dtype=np.float64)
    except (TypeError, ValueError):
        raise PrlearnError(f"phase_deg: must be numbers (degrees), got {phase_deg!r}") from None
    require(g.ndim <= 1, f"phase_deg: must be one angle per image, got shape {g.shape}")
    g = g.reshape(-1)
    require(len(g) == count, f"phase_deg: {len(g)} angle(s) for {count} image(s); give one phase angle per image")
    return g.astype(np.float32)


class Recognizer:
    """A trained run's answer to "which object is this, or is it unknown" (module docstring).

    ``backend``: a :class:`TorchBackend` or :class:`OnnxBackend`; ``energy_thresholds_by_bin``: the novelty gate
    (None: off, every image answered with a known name); ``fusion``: the fitted track fusion (:meth:`track`);
    ``batch_size``: images per network call.
    """

    def __init__(self, backend: TorchBackend | OnnxBackend, energy_thresholds_by_bin: tuple[float, ...] | None = None,
                 fusion: FittedFusion | None = None, batch_size: int = 256):
        require(energy_thresholds_by_bin is None or (len(energy_thresholds_by_bin) == len(backend.bins)
                                                     and np.isfinite(energy_thresholds_by_bin).all()),
                f"novelty: need one finite energy threshold per bin ({len(backend.bins)}), got {energy_thresholds_by_bin}")
        require(fusion is None or len(fusion.gate.thresholds_by_bin) == len(backend.bins),
                f"fusion: a track gate of {len(fusion.gate.thresholds_by_bin) if fusion else 0} bins for "
                f"{len(backend.bins)}")
        require(isinstance(batch_size, int) and batch_size >= 1, f"batch_size: must be >= 1, got {batch_size!r}")
        self.backend = backend
        self.thresholds = None if energy_thresholds_by_bin is None else np.asarray(energy_thresholds_by_bin, float)
        self.fusion = fusion
        self.batch_size = batch_size

    @classmethod
    def load(cls, path: str | Path, backend: str | None = None, routing: str | None = None,
             evaluation: str | Path | None = None, threads: int | None = None, batch_size: int = 256) -> Recognizer:
        """The recogniser of a run folder (its best checkpoints, temperatures and, from its evaluation, the novelty
        gate and track fusion) or of an exported ``recognizer.onnx`` (with the gates ``scripts/export_onnx.py``
        wrote beside it, ``recognizer.json``).

        ``backend``: ``torch`` or ``onnx`` (None: ``torch`` for a run folder, ``onnx`` for an ONNX file; ``onnx``
        with a run folder takes ``RUN/onnx/recognizer.onnx``); ``routing``: the run's (None) or another
        (``prlearn.learn.recognizer``; torch only); ``evaluation``: the evaluation folder whose gates to use (None:
        ``RUN/eval``); ``threads``: CPU threads of the backend (None: its default).
        """
        path = Path(path)
        require(backend in (None, *BACKENDS), f"backend: must be one of {BACKENDS} or null, got {backend!r}")
        if path.is_dir() and not (path / "config.yaml").is_file() and (path / ONNX_NAME).is_file():
            path = path / ONNX_NAME  # an export folder (RUN/onnx, or export_onnx.py's out=)
        if path.suffix == ".onnx" or path.is_file():
            require(backend in (None, "onnx"), f"backend: {path} is an ONNX file; load a run folder for torch")
            require(routing is None, "routing: an exported graph has its routing built in; export it again to change it")
            return cls._from_onnx(path, evaluation, threads, batch_size)
        run = Run.open(path)
        if backend == "onnx":
            require(routing is None, "routing: an exported graph has its routing built in; export it again to change it")
            return cls._from_onnx(run.onnx_path, evaluation, threads, batch_size)
        engine = TorchBackend.load(run.path, routing, threads)
        thresholds, fusion = gates_of_evaluation(Path(evaluation) if evaluation else run.evaluation_path,
                                                 engine.class_names, required=evaluation is not None)
        return cls(engine, thresholds, fusion, batch_size)

    @classmethod
    def _from_onnx(cls, path: Path, evaluation: str | Path | None, threads: int | None, batch_size: int) -> Recognizer:
        engine = OnnxBackend.load(path, threads)
        if evaluation is not None:
            thresholds, fusion = gates_of_evaluation(Path(evaluation), engine.class_names, required=True)
        else:
            thresholds, fusion = _gates_of_sidecar(gates_path(path), engine.class_names)
        return cls(engine, thresholds, fusion, batch_size)

    @property
    def class_names(self) -> tuple[str, ...]:
        return self.backend.class_names

    @property
    def bins(self) -> tuple[PhaseBin, ...]:
        return self.backend.bins

    def _logits(self, images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
        """Calibrated logits [N, C] of unit images [N, 1, H, W] at phases [N] (degrees) inside the bins, in batches."""
        out = [self.backend.logits(images[i:i + self.batch_size], phase_deg[i:i + self.batch_size])
               for i in range(0, len(images), self.batch_size)]
        return np.concatenate(out) if out else np.zeros((0, len(self.class_names)), np.float32)

    def recognize(self, images, phase_deg) -> Recognition | list[Recognition]:
        """The answer for one image [H, W] (a :class:`Recognition`) or for each of a batch [N, H, W] or
        [N, 1, H, W] (a list), at the phase angle of each (degrees; a number for one image, [N] for a batch)."""
        unit, single = unit_images(images, self.backend.image_size)
        phase = phase_angles(phase_deg, len(unit))
        answers = self._answers(unit, phase)
        return answers[0] if single else answers

    def _answers(self, unit: np.ndarray, phase: np.ndarray) -> list[Recognition]:
        n, names = len(unit), self.class_names
        if n == 0:
            return []
        flat = unit.reshape(n, -1)
        finite = np.isfinite(flat).all(axis=1)
        with np.errstate(invalid="ignore"):  # a NaN row's extremes are NaN; such a row is not finite already
            in_range = finite & (flat.min(axis=1, initial=np.inf) >= 0) & (flat.max(axis=1, initial=-np.inf) <= 1)
        routed = bin_for_phase(np.where(np.isfinite(phase), phase, -1.0), self.bins)
        asked = in_range & (routed >= 0)
        logits = np.full((n, len(names)), np.nan, dtype=np.float32)
        rows = np.flatnonzero(asked)
        if rows.size:
            logits[rows] = self._logits(unit[rows], phase[rows])
        answered = asked & np.isfinite(logits).all(axis=1)
        probabilities = np.full(logits.shape, np.nan)
        energy = np.full(n, np.nan)
        if answered.any():
            probabilities[answered] = np.exp(log_softmax(logits[answered].astype(np.float64)))
            energy[answered] = -logsumexp(logits[answered].astype(np.float64))
        novel = np.zeros(n, dtype=bool)
        if self.thresholds is not None:
            novel = answered & (energy > self.thresholds[np.maximum(routed, 0)])
        reasons = np.select([~finite, ~in_range, routed < 0, ~answered, novel],
                            [NON_FINITE, OUT_OF_RANGE, OUTSIDE_BINS, BLANK, UNKNOWN], "")
        best = np.where(answered, np.nan_to_num(probabilities, nan=-1.0).argmax(axis=1), -1)
        return [Recognition(name=names[best[i]] if not reasons[i] else None,
                            probability=float(probabilities[i, best[i]]) if answered[i] else float("nan"),
                            probabilities=probabilities[i], novel=bool(novel[i]),
                            bin=int(routed[i]) if routed[i] >= 0 else None, reason=str(reasons[i]) or None,
                            energy=float(energy[i]), logits=logits[i], class_names=names)
                for i in range(n)]

    def track(self):
        """A running track of frames of one object (:class:`prlearn.recognition.Track`), fused frame by frame with
        the run's fitted fusion; a one-line error when the run's evaluation fitted none."""
        from prlearn.recognition.track import Track

        require(self.fusion is not None, f"track: {self.backend.source} has no fitted track fusion; evaluate the run "
                "with its tracks (scripts/evaluate.py run_dir=RUN) and, for an ONNX model, export it again")
        return Track(self, self.fusion)


def gates_path(onnx_path: Path) -> Path:
    """The gates ``scripts/export_onnx.py`` writes beside an exported graph: ``recognizer.onnx`` -> ``recognizer.json``."""
    return Path(onnx_path).with_suffix(".json")


GATE_OFF = "the novelty gate is off (every answered image gets a known name)"


def gates_of_evaluation(folder: Path, class_names: tuple[str, ...], required: bool = False
                        ) -> tuple[tuple[float, ...] | None, FittedFusion | None]:
    """The energy gate and the track fusion of an evaluation folder, checked against the networks' classes.
    Without an evaluation there: a one-line error when ``required`` (a folder the user named), else (None, None) and
    a warning."""
    if not (folder / "report.json").is_file():
        require(not required, f"evaluation: {folder} holds no report.json; pass a folder scripts/evaluate.py wrote")
        log.warning("%s: no report.json; %s until the run is evaluated (scripts/evaluate.py)", folder, GATE_OFF)
        return None, None
    evaluation = Evaluation.open(folder)
    names = evaluation.report.get("class_names")
    require(names is None or tuple(names) == tuple(class_names), f"evaluation: {folder} evaluated networks of the "
            f"classes {names}, but these know {list(class_names)}; use the run's own evaluation")
    return evaluation.novelty.energy_thresholds_by_bin, evaluation.fusion()


def gates_of_run(run: Run, class_names: tuple[str, ...], evaluation: Path | None = None) -> dict:
    """What an exported graph needs beside it to answer as the run does (``recognizer.json``): the classes, the energy
    gate and the fitted track fusion of the run's evaluation (``evaluation``: another folder; None where there is no
    evaluation, with a warning)."""
    thresholds, fusion = gates_of_evaluation(evaluation or run.evaluation_path, class_names)
    return {"class_names": list(class_names), "evaluation": str(evaluation or run.evaluation_path),
            "energy_threshold_at_95_recall_by_bin": None if thresholds is None else list(thresholds),
            "track_fusion": None if fusion is None else fusion.as_dict()}


def _gates_of_sidecar(path: Path, class_names: tuple[str, ...]) -> tuple[tuple[float, ...] | None, FittedFusion | None]:
    if not path.is_file():
        log.warning("%s: missing; %s; export the run again after evaluating it", path, GATE_OFF)
        return None, None
    gates = read_json(path)
    names = gates.get("class_names")
    require(names == list(class_names), f"{path}: written for the classes {names}, but the graph beside it has "
            f"{list(class_names)}; export the run again")
    thresholds = gates.get("energy_threshold_at_95_recall_by_bin")
    fusion = gates.get("track_fusion")
    require(thresholds is None or (isinstance(thresholds, list) and all(isinstance(t, (int, float)) for t in thresholds)),
            f"{path}: energy_threshold_at_95_recall_by_bin must be a list of numbers or null")
    if thresholds is None:
        log.warning("%s: exported before the run was evaluated; %s; export it again after scripts/evaluate.py",
                    path, GATE_OFF)
    return (None if thresholds is None else tuple(float(t) for t in thresholds),
            None if fusion is None else FittedFusion.from_dict(fusion, f"{path}: track_fusion"))
