"""Where the logits of :class:`prlearn.recognition.Recognizer` and of an evaluation come from: a run's checkpoints
(torch) or an exported ``recognizer.onnx`` (onnxruntime alone, no torch).

Both take images in the stored convention (16-bit value / 65535, float32 [N, 1, H, W]) and phase angles [N] in
degrees, route each image to its bin network(s) by phase, apply the bins' temperatures, and return calibrated
logits [N, C], NaN for an image the input normalisation rejects (``prlearn.learn.model.InputNormalization``: no
object above the background). Every phase angle given to :meth:`logits` lies inside an operational range (the
recogniser checks that first).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from prlearn.errors import PrlearnError, first_line, require
from prlearn.geometry.phase import PhaseBin, bins_from_config


@dataclass
class TorchBackend:
    """A run's best checkpoints behind the phase router (``prlearn.learn.load_recognizer``), in eval mode."""

    module: object  # prlearn.learn.recognizer.PhaseBinnedRecognizer; torch is imported by :meth:`load`
    source: str

    @classmethod
    def load(cls, run_dir: Path, routing: str | None = None, threads: int | None = None) -> TorchBackend:
        import torch

        from prlearn.learn.checkpoints import load_recognizer

        if threads:
            torch.set_num_threads(int(threads))
        return cls(load_recognizer(run_dir, routing), str(run_dir))

    @property
    def class_names(self) -> tuple[str, ...]:
        return tuple(self.module.class_names)

    @property
    def bins(self) -> tuple[PhaseBin, ...]:
        return tuple(self.module.bins)

    @property
    def image_size(self) -> tuple[int, int] | None:
        """The (height, width) the networks need, or None: any size (the crop is made inside the network)."""
        return None

    def logits(self, images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
        import torch

        with torch.inference_mode():
            return self.module(torch.from_numpy(images), torch.from_numpy(phase_deg)).numpy()


@dataclass
class OnnxBackend:
    """An exported ``recognizer.onnx`` (``prlearn.learn.export``) in onnxruntime; its metadata names the classes,
    bins and routing."""

    session: object  # onnxruntime.InferenceSession
    source: str
    class_names: tuple[str, ...]
    bins: tuple[PhaseBin, ...]
    image_size: tuple[int, int] | None

    @classmethod
    def load(cls, path: Path, threads: int | None = None) -> OnnxBackend:
        import onnxruntime as ort

        require(path.is_file(), f"{path}: no exported model; run scripts/export_onnx.py run_dir=RUN first")
        options = ort.SessionOptions()
        if threads:
            options.intra_op_num_threads = int(threads)
        # Idle intra-op threads sleep instead of spinning, so that the frames read and decoded beside inference
        # (scripts/recognize.py) get the cores between network calls.
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
        try:
            session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        except Exception as exc:  # noqa: BLE001 (onnxruntime raises its own exception types for a bad file)
            raise PrlearnError(f"{path}: not a loadable ONNX model ({first_line(exc)}); "
                               "export it again with scripts/export_onnx.py") from None
        inputs = {i.name: i for i in session.get_inputs()}
        require(set(inputs) == {"image", "phase_deg"}, f"{path}: inputs {sorted(inputs)}, expected image and "
                "phase_deg (the combined recognizer.onnx, not a single bin's)")
        meta = session.get_modelmeta().custom_metadata_map
        try:
            names = tuple(json.loads(meta["class_names"]))
            bins = bins_from_config(json.loads(meta["bins"]))
        except (KeyError, ValueError, TypeError, AttributeError) as exc:
            raise PrlearnError(f"{path}: no prlearn metadata (class_names, bins: {first_line(exc)}); "
                               "export it with scripts/export_onnx.py") from None
        shape = inputs["image"].shape
        size = tuple(shape[2:]) if all(isinstance(s, int) for s in shape[2:]) else None
        return cls(session, str(path), names, bins, size)

    def logits(self, images: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
        return self.session.run(["logits"], {"image": images, "phase_deg": phase_deg})[0]
