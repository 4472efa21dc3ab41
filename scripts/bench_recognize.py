"""Throughput of ``scripts/recognize.py`` on a folder of frames against the bare network's inference rate, in one run.

Builds five untrained bin networks of the default model config (the time does not depend on the weights), exports
them as ``recognizer.onnx`` with a novelty gate beside it, writes ``--frames`` 16-bit PNG frames of the default camera
(a lit blob on sky noise) and a phases CSV, then prints one JSON line:
- ``bare_onnx_images_per_s_<t>thread``: ``recognizer.onnx`` in onnxruntime on frames already in memory, float32,
  in batches of ``--batch`` (``t`` = 1 and 2 intra-op threads), in the session the command uses;
- ``recognize_images_per_s_<t>thread``: :func:`prlearn.tasks.recognize.run_recognize` over the folder (list, read
  and decode every PNG, gate, write ``recognitions.csv``) with the same backend and threads;
- ``ratio_<t>thread``: recognize / bare (the goal: >= 0.8);
- ``api_first_answer_s`` / ``command_first_answer_s``: wall time from a cold Python start to the first answer,
  ``Recognizer.load(onnx).recognize(one frame)`` and ``scripts/recognize.py`` on a folder of one frame.

    python scripts/bench_recognize.py [--frames 10000] [--batch 256]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from prlearn.files import write_json, write_png
from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import SEED_BINS
from prlearn.learn.backends import OnnxBackend
from prlearn.learn.export import export_recognizer
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.recognizer import PhaseBinnedRecognizer
from prlearn.recognition.recognizer import gates_path
from prlearn.tasks.recognize import run_recognize

ROOT = Path(__file__).resolve().parents[1]


def frames(count: int, camera: PinholeCamera, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``count`` uint16 frames [N, H, W] of a Gaussian blob at a random place and size on read noise, and phases."""
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[:camera.height, :camera.width]
    centre = rng.uniform(16, camera.width - 16, (count, 2))
    sigma = rng.uniform(2, 8, count)
    blob = np.exp(-((u - centre[:, :1, None]) ** 2 + (v - centre[:, 1:, None]) ** 2) / (2 * sigma[:, None, None] ** 2))
    images = 600 + 30000 * blob + rng.normal(0, 20, blob.shape)
    return np.clip(images, 0, 65535).astype(np.uint16), rng.uniform(0, 134, count)


def export(folder: Path, camera: PinholeCamera) -> Path:
    torch.manual_seed(0)
    config = ModelConfig()
    names = tuple(f"object{i}" for i in range(config.num_classes))
    recognizer = PhaseBinnedRecognizer([FiveConvNet(config).eval() for _ in SEED_BINS], SEED_BINS, names)
    images, phase = frames(8, camera, seed=1)
    export_recognizer(recognizer, folder, images[:, None].astype(np.float32) / 65535, phase.astype(np.float32))
    path = folder / "recognizer.onnx"
    write_json(gates_path(path), {"class_names": list(names), "track_fusion": None,
                                  "energy_threshold_at_95_recall_by_bin": [-2.0] * len(SEED_BINS)})
    return path


def bare_rate(path: Path, images: np.ndarray, phase: np.ndarray, batch: int, threads: int) -> float:
    """The graph alone on frames in memory, in the session the command uses (same options and threads)."""
    session = OnnxBackend.load(path, threads).session
    unit = images[:, None].astype(np.float32) / np.float32(65535)
    g = phase.astype(np.float32)
    session.run(["logits"], {"image": unit[:batch], "phase_deg": g[:batch]})
    start = time.perf_counter()
    for i in range(0, len(unit), batch):
        session.run(["logits"], {"image": unit[i:i + batch], "phase_deg": g[i:i + batch]})
    return len(unit) / (time.perf_counter() - start)


def command_rate(path: Path, folder: Path, out: Path, batch: int, threads: int) -> float:
    cfg = {"run": str(path), "images": str(folder), "phases": str(folder / "phases.csv"), "phase_key": None,
           "backend": None, "evaluation": None, "batch_size": batch, "threads": threads, "progress": False}
    start = time.perf_counter()
    report = run_recognize(cfg, out)
    return report["frames"] / (time.perf_counter() - start)


def cold_seconds(args: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, cwd=cwd, timeout=600)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10000)
    parser.add_argument("--batch", type=int, default=256)
    a = parser.parse_args()
    camera = PinholeCamera()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = export(tmp / "onnx", camera)
        images, phase = frames(a.frames, camera)
        folder = tmp / "frames"
        folder.mkdir()
        for i, image in enumerate(images):
            write_png(folder / f"frame_{i:05d}.png", image)
        (folder / "phases.csv").write_text("file,phase_deg\n" + "".join(
            f"frame_{i:05d}.png,{g}\n" for i, g in enumerate(phase)))
        result = {"frames": a.frames, "batch": a.batch, "camera_px": camera.width}
        for threads in (1, 2):
            bare = bare_rate(path, images, phase, a.batch, threads)
            command = command_rate(path, folder, tmp / f"out{threads}", a.batch, threads)
            result |= {f"bare_onnx_images_per_s_{threads}thread": round(bare, 1),
                       f"recognize_images_per_s_{threads}thread": round(command, 1),
                       f"ratio_{threads}thread": round(command / bare, 3)}
        one = tmp / "one"
        one.mkdir()
        write_png(one / "frame.png", images[0])
        (one / "phases.csv").write_text(f"file,phase_deg\nframe.png,{phase[0]}\n")
        probe = (f"import numpy as np; from prlearn import Recognizer; from prlearn.files import read_png; "
                 f"Recognizer.load({str(path)!r}).recognize(read_png({str(one / 'frame.png')!r}), {phase[0]})")
        result["api_first_answer_s"] = round(cold_seconds([sys.executable, "-c", probe], tmp), 2)
        result["command_first_answer_s"] = round(cold_seconds(
            [sys.executable, str(ROOT / "scripts" / "recognize.py"), f"run={path}", f"images={one}",
             f"phases={one / 'phases.csv'}", f"hydra.run.dir={tmp / 'cold'}", "progress=false"], tmp), 2)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
