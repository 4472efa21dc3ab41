"""Cost of a streamed training view against a stored one and against the training step, in one run.

Prints one JSON line:
- ``stream``: per samples-per-pixel setting, training images/s and views/s of
  :class:`prlearn.learn.stream.StreamedViews` (batched render + randomised sensor + crop, the
  quick experiment's camera and catalog, bin ``--bin``), timed over ``--blocks`` blocks after one
  warm-up block;
- ``stored_views_per_s``: views/s of the dataset writer (``render_dataset``: render at 16 spp,
  two sensor settings, four PNGs per view) on a temporary dataset of the same camera, bin and
  catalog;
- ``train_images_per_s``: training steps on crops (``scripts/bench_train.py``'s measurement);
- ratios: each stream setting's views/s over the writer's (``views_vs_stored``) and its images/s
  over the training step's (``images_vs_training``; above 1 the stream keeps ahead of training);
- ``stored_sensors``: the same per samples-per-pixel setting with ``stream.sensor_source=stored`` (each view
  seen through the dataset's crisp and blurry settings, as the main job's pool renders it), with the same ratios;
- ``shape_variants``: views/s at 8 spp with K meshes per object (``stream.shape_variants``, each
  variant its own render pass), and ``vs_one_mesh``, its ratio to K = 1.

Every rate is the median of ``--repeats`` rounds, each measuring the writer and then every
stream setting in turn: this 2-core machine's speed drifts by up to a quarter within minutes,
and interleaving lets a drift reach the writer and the stream alike, so the ratios hold.

    python scripts/bench_stream.py [--spp 2 4 8 16] [--variants 1 4 8] [--blocks 3] [--bin 2] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from statistics import median_low

import torch

from prlearn.learn.model import FiveConvNet
from prlearn.learn.stream import StreamedViews, StreamSettings
from prlearn.render.dataset import render_dataset
from prlearn.render.spec import DatasetSpec

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_train import default_module, synthetic_bin, train_images_per_s  # noqa: E402


def stream_rate(spec: DatasetSpec, bin_index: int, settings: StreamSettings, blocks: int) -> dict:
    stream = StreamedViews(spec, bin_index, settings, seed=0, normalize=FiveConvNet().normalize)
    per_block = settings.batches_per_block
    stream.block(range(0, per_block))  # warm-up: scenes and kernels
    start = time.perf_counter()
    images = sum(len(labels) for k in range(1, blocks + 1)
                 for _, labels in stream.block(range(k * per_block, (k + 1) * per_block)))
    seconds = time.perf_counter() - start
    return {"spp": settings.spp, "images_per_s": round(images / seconds, 1),
            "views_per_s": round(images / settings.sensor_draws / seconds, 1), "resampled_views": stream.resampled}


def stored_rate(spec: DatasetSpec, bin_index: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        one_bin = replace(spec, name="bench", root=Path(tmp), bins=(replace(spec.bins[bin_index], index=0),),
                          images_per_object_per_bin=40, split_fractions=(1.0, 0.0, 0.0))
        render_dataset(replace(one_bin, name="warmup", images_per_object_per_bin=2), progress=False)
        start = time.perf_counter()
        report = render_dataset(one_bin, progress=False)
        return report.rendered / (time.perf_counter() - start)


def median_row(rows: list[dict]) -> dict:
    """The repeat of median views/s (the lower middle one of an even count: always a measured row)."""
    return sorted(rows, key=lambda row: row["views_per_s"])[(len(rows) - 1) // 2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spp", type=int, nargs="+", default=[2, 4, 8, 16])
    parser.add_argument("--variants", type=int, nargs="+", default=[1, 4, 8])
    parser.add_argument("--blocks", type=int, default=3)
    parser.add_argument("--bin", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    spec = DatasetSpec(name="quick")  # the quick experiment's camera (64 x 64), extents and the 14 objects
    configs = ([StreamSettings(spp=spp) for spp in args.spp]
               + [StreamSettings(spp=spp, sensor_source="stored") for spp in args.spp]
               + [StreamSettings(spp=8, shape_variants=k) for k in args.variants])
    measured, writer = [[] for _ in configs], []
    for _ in range(args.repeats):  # the writer and every setting in turn, so a drift of the machine reaches them all
        writer.append(stored_rate(spec, args.bin))
        for rows, settings in zip(measured, configs):
            rows.append(stream_rate(spec, args.bin, settings, args.blocks))
    rows = [median_row(r) for r in measured]
    n = len(args.spp)
    stream, fixed = rows[:n], rows[n:2 * n]
    variants = [{"shape_variants": k, **row} for k, row in zip(args.variants, rows[2 * n:])]
    for row in variants:
        row["vs_one_mesh"] = round(row["views_per_s"] / variants[0]["views_per_s"], 2)
    stored = median_low(writer)  # as median_row: a measured rate
    module = default_module()
    training, _ = train_images_per_s(module, synthetic_bin(20_000), 64, 200, on_crops=True)
    for row in stream + fixed:
        row["views_vs_stored"] = round(row["views_per_s"] / stored, 2)
        row["images_vs_training"] = round(row["images_per_s"] / training, 2)
    print(json.dumps({"stream": stream, "stored_sensors": fixed, "shape_variants": variants, "stored_views_per_s": round(stored, 1),
                      "stored_views_per_s_repeats": [round(w, 1) for w in writer], "repeats": args.repeats,
                      "train_images_per_s": round(training, 1), "bin": args.bin,
                      "views_per_object": StreamSettings().views_per_object, "sensor_draws": StreamSettings().sensor_draws,
                      "threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main()
