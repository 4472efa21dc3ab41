"""Export a run to ONNX for flight-like inference: ``RUN/onnx/bin<k>.onnx`` and ``recognizer.onnx``.

Inputs are the stored 16-bit images divided by 65535 (``image`` [N, 1, H, W] float32, rows
first) and, for the combined model, ``phase_deg`` [N] float32; the output is ``logits``
[N, C]. Input normalisation (background, peak, scale-normalised crop) is part of each
graph, the batch axis is dynamic (the image size is fixed to the training camera's), and
the metadata holds the class names, the bins, the model config, the number of ensemble members per bin
(``prlearn.learn.ensemble``; 1 for a run's own networks) and the input convention.
The combined model evaluates every bin network and combines them per image by its phase
angle as the recogniser's ``routing`` says (metadata ``routing``; NaN logits outside every
operational range). TorchScript exporter (``dynamo=False``), opset 17.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np
import onnx
import torch

from prlearn.errors import PrlearnError, require
from prlearn.files import atomic_write_bytes, write_json
from prlearn.learn.ensemble import MemberMean
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from prlearn.render.store import StoredDataset

OPSET = 17
INPUT_CONVENTION = "image: stored 16-bit image / 65535, float32 [N, 1, H, W]; phase_deg: float32 [N], degrees"


def _metadata(recognizer: PhaseBinnedRecognizer, bin_index: int | None) -> dict[str, str]:
    net = recognizer.networks[0]
    return {
        "class_names": json.dumps(list(recognizer.class_names)),
        "bins": json.dumps([{"index": b.index, "train_deg": list(b.train_deg),
                             "operational_deg": list(b.operational_deg)} for b in recognizer.bins]),
        "bin": "all" if bin_index is None else str(bin_index),
        "routing": recognizer.routing if bin_index is None else "single bin",
        "model_config": json.dumps(net.config.as_dict()),
        "members": str(len(net.members) if isinstance(net, MemberMean) else 1),  # a deep ensemble's runs per bin
        "input": INPUT_CONVENTION,
        "normalization": "inside the graph: per-image background quantile, peak, scale-normalised crop, gamma",
        "producer": "prlearn",
    }


def _export(module: torch.nn.Module, args: tuple, names: list[str], path: Path, metadata: dict[str, str]) -> None:
    tmp = path.with_suffix(".tmp.onnx")
    dynamic = {n: {0: "batch"} for n in names} | {"logits": {0: "batch"}}
    try:
        with warnings.catch_warnings():  # the image size becomes a constant of the graph: intended
            warnings.simplefilter("ignore", torch.jit.TracerWarning)
            torch.onnx.export(module, args, str(tmp), input_names=names, output_names=["logits"],
                              dynamic_axes=dynamic, opset_version=OPSET, dynamo=False)
        model = onnx.load(str(tmp))
    except OSError as exc:  # a full disk or a file-size limit: one line, and no half-written graph left behind
        raise PrlearnError(f"{path}: cannot write the exported graph ({exc.strerror or exc})") from None
    finally:
        tmp.unlink(missing_ok=True)
    for key, value in metadata.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, value
    onnx.checker.check_model(model)
    atomic_write_bytes(path, model.SerializeToString())


def max_difference(path: Path, recognizer: PhaseBinnedRecognizer, images: np.ndarray, phase_deg: np.ndarray) -> float:
    """Largest |onnxruntime - torch| logit difference of the combined model on a batch."""
    import onnxruntime as ort

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    ours = session.run(["logits"], {"image": images, "phase_deg": phase_deg})[0]
    with torch.no_grad():
        theirs = recognizer(torch.from_numpy(images), torch.from_numpy(phase_deg)).numpy()
    return float(np.abs(ours - theirs).max())


def latency_ms(path: Path, feed: dict[str, np.ndarray], repeats: int = 200) -> float:
    """Median onnxruntime latency (ms) of one call with ``feed`` (one image) on one CPU thread."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    for _ in range(10):
        session.run(["logits"], feed)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        session.run(["logits"], feed)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def export_recognizer(recognizer: PhaseBinnedRecognizer, out: Path, images: np.ndarray, phase_deg: np.ndarray) -> dict:
    """Write the per-bin and combined ONNX models into ``out``; check parity and time them on ``images``."""
    require(images.ndim == 4 and images.shape[1] == 1, f"export: images must be [N, 1, H, W], got {images.shape}")
    recognizer = recognizer.eval()
    out.mkdir(parents=True, exist_ok=True)
    x, g = torch.from_numpy(images[:2]), torch.from_numpy(phase_deg[:2])
    for k, net in enumerate(recognizer.networks):
        _export(net.eval(), (x,), ["image"], out / f"bin{k}.onnx", _metadata(recognizer, k))
    combined = out / "recognizer.onnx"
    _export(recognizer, (x, g), ["image", "phase_deg"], combined, _metadata(recognizer, None))
    report = {
        "files": [str(out / f"bin{k}.onnx") for k in range(len(recognizer.networks))] + [str(combined)],
        "opset": OPSET,
        "parity_images": len(images),
        "max_abs_logit_difference": max_difference(combined, recognizer, images, phase_deg),
        "latency_ms_per_image_1_thread": latency_ms(combined, {"image": images[:1], "phase_deg": phase_deg[:1]}),
        "latency_ms_per_image_1_thread_one_bin": latency_ms(out / "bin0.onnx", {"image": images[:1]}),
    }
    write_json(out / "export.json", report)
    return report


def parity_images(dataset: Path, sensor: str, count: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """``count`` test images of a dataset, evenly spread over its manifest, and their phase angles: the
    inputs on which the exported graph is checked against torch."""
    store = StoredDataset.open(dataset)
    test = store.manifest.where("test")
    rows = test.select(np.linspace(0, len(test) - 1, min(count, len(test))).astype(int))
    return store.read_unit(sensor, rows["file"]), rows["phase_deg"].astype(np.float32)
