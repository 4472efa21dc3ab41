"""Cost of track fusion against the recogniser's inference of the same frame, in one run.

Prints one JSON line:
- ``onnx_ms_per_frame``: median onnxruntime latency of ``recognizer.onnx`` on one image and its
  phase angle, one CPU thread (``prlearn.learn.export.latency_ms``), for five bin networks of the
  default model config at the default camera size (untrained weights: the time does not depend
  on them);
- ``fusion_us_per_frame``: median time of :meth:`prlearn.learn.fusion.FusedTrack.update` (add one
  frame's logits, return the posterior), over ``--tracks`` tracks of ``--frames`` frames;
- ``fusion_batch_us_per_frame``: the whole-track posterior of every track at once, per frame
  (``TrackFusion.posterior`` on [tracks, frames, classes], as the evaluation uses it);
- ``ratio``: fusion_us_per_frame / (1000 onnx_ms_per_frame), the share fusion adds to a frame.

    python scripts/bench_fusion.py [--tracks 200] [--frames 20] [--correlation 0.3] [--model equicorrelated]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from prlearn.geometry.camera import PinholeCamera
from prlearn.geometry.phase import SEED_BINS
from prlearn.learn.export import export_recognizer
from prlearn.learn.fusion import TrackFusion
from prlearn.learn.model import FiveConvNet, ModelConfig
from prlearn.learn.recognizer import PhaseBinnedRecognizer


def onnx_ms_per_frame(camera: PinholeCamera, folder: Path) -> tuple[float, int]:
    """Latency (ms) of the combined ONNX model on one frame, and the number of classes."""
    torch.manual_seed(0)
    config = ModelConfig()
    networks = [FiveConvNet(config).eval() for _ in SEED_BINS]
    recognizer = PhaseBinnedRecognizer(networks, SEED_BINS, tuple(f"object{i}" for i in range(config.num_classes)))
    rng = np.random.default_rng(0)
    images = (rng.random((8, 1, camera.height, camera.width)) * 0.02).astype(np.float32)
    images[:, :, 24:40, 24:40] += 0.5
    phase = rng.uniform(0, 134, 8).astype(np.float32)
    report = export_recognizer(recognizer, folder, images, phase)
    return report["latency_ms_per_image_1_thread"], config.num_classes


def fusion_us_per_frame(fusion: TrackFusion, logits: np.ndarray) -> float:
    """Median time (us) of one ``FusedTrack.update``, over every frame of every track."""
    times = []
    for track in logits:
        running = fusion.start()
        for row in track:
            start = time.perf_counter()
            running.update(row)
            times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tracks", type=int, default=200)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--correlation", type=float, default=0.3)
    parser.add_argument("--model", default="equicorrelated")
    args = parser.parse_args()
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        onnx_ms, classes = onnx_ms_per_frame(PinholeCamera(), Path(tmp))
    fusion = TrackFusion(args.correlation, args.model)
    logits = np.random.default_rng(1).normal(size=(args.tracks, args.frames, classes)) * 3
    per_frame = fusion_us_per_frame(fusion, logits)
    start = time.perf_counter()
    fusion.posterior(logits)
    batch = 1e6 * (time.perf_counter() - start) / logits[..., 0].size
    print(json.dumps({"bench": "fusion", "classes": classes, "tracks": args.tracks, "frames": args.frames,
                      "model": args.model, "onnx_ms_per_frame": round(onnx_ms, 4),
                      "fusion_us_per_frame": round(per_frame, 2), "fusion_batch_us_per_frame": round(batch, 3),
                      "ratio": round(per_frame / (1e3 * onnx_ms), 5)}))


if __name__ == "__main__":
    main()
