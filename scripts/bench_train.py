"""Training throughput of the default bin network against the machine's matmul limit, in one run.

Prints one JSON line: ``train_images_per_s`` (forward + backward + AdamW step of the
default network (``ModelConfig()``, the ``model`` group's default) with the default recipe (``Recipe()``), at the default
batch size (``data.batch_size`` of ``conf/train.yaml``), 64 x 64 uint16 images held in RAM
as a bin of ``--bin-images`` items and fed through the training DataLoader),
``achieved_gflops`` (3x forward multiply-add FLOPs of the convolutions and FC layers per
image, ``training_flops_per_image``), ``matmul_gflops`` (float32 2048 x 2048 matrix
products on the same threads, the best of five timings before and five after the training
steps) and their ratio ``fraction_of_matmul``, plus the peak
resident memory with that bin in RAM.

With the default recipe (no augmentation) training runs on crops made once per bin, as
:meth:`prlearn.learn.module.RecognizerModule.setup` arranges; ``crop_seconds`` is the time
that takes for the whole bin, outside the timed steps. ``per_step_normalisation_images_per_s``
times the same steps with every batch passed through the recipe's augmentation and
normalised in the step, as a recipe with augmentation trains (the default's augmentation is
off, so this adds the normalisation alone); ``speedup_over_per_step_normalisation`` is the ratio.
``crop_seconds_noise_floor`` crops the same bin with ``model.noise_floor: 3`` (the main job's input, one top-k
more a batch), and ``noise_floor_crop_cost`` is its ratio to ``crop_seconds``.

    python scripts/bench_train.py [--batch-size N] [--steps 200] [--bin-images 100000]
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import time
from pathlib import Path

import numpy as np
import torch
import yaml

from prlearn.learn.data import BinImages, CropImages, batch_loader
from prlearn.learn.model import FiveConvNet, ModelConfig, training_flops_per_image
from prlearn.learn.module import Recipe, RecognizerModule

CONF = Path(__file__).resolve().parent.parent / "conf"


def matmul_gflops(size: int = 2048, repeats: int = 5, rounds: int = 5) -> float:
    """The best of ``rounds`` timings of ``repeats`` float32 size x size products: the practical limit."""
    a, b = torch.randn(size, size), torch.randn(size, size)
    for _ in range(3):
        a @ b
    best = 0.0
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(repeats):
            a @ b
        best = max(best, 2.0 * size**3 * repeats / (time.perf_counter() - start) / 1e9)
    return best


def default_batch_size() -> int:
    return int(yaml.safe_load((CONF / "train.yaml").read_text())["data"]["batch_size"])


def default_module() -> RecognizerModule:
    return RecognizerModule(ModelConfig().as_dict(), Recipe().as_dict(), [str(i) for i in range(14)], 0)


def synthetic_bin(count: int, seed: int = 0) -> BinImages:
    """``count`` 64 x 64 uint16 images in RAM (a noisy blob each), as the data module holds a bin."""
    rng = np.random.default_rng(seed)
    images = rng.integers(92, 109, (count, 64, 64), dtype=np.uint16)  # bias + read noise, no float copy
    images[:, 20:44, 24:40] += rng.integers(5000, 40000, (count, 1, 1), dtype=np.uint16)
    zeros = np.zeros(count)
    return BinImages(paths=[Path("synthetic.png")] * count, labels=rng.integers(0, 14, count), phase_deg=zeros,
                     extent_px=zeros, objects=zeros, sensors=zeros, bins=zeros, images=images)


def timed_crops(data: BinImages, normalize: torch.nn.Module) -> tuple[CropImages, float]:
    """The whole bin's crops by ``normalize``, made once as training on crops does, and the seconds they took."""
    start = time.perf_counter()
    crops = CropImages.of(data, normalize)
    return crops, time.perf_counter() - start


def train_images_per_s(module: RecognizerModule, data: BinImages, batch_size: int, steps: int,
                       on_crops: bool) -> tuple[float, float]:
    """Training images/s over ``steps`` steps, and the seconds spent making crops beforehand (0 without them).

    ``on_crops``: train on crops made once (:class:`CropImages`), as training does for a
    recipe without augmentation (:meth:`RecognizerModule.setup`); else augment and normalise
    every batch in the step.
    """
    optimizer = module.make_optimizer()
    train, crop_seconds = timed_crops(data, module.net.normalize) if on_crops else (data, 0.0)
    batches = (batch for _ in range(steps + 5) for batch in batch_loader(train, batch_size, shuffle=True))
    module.train()
    for step in range(steps + 5):
        if step == 5:
            start = time.perf_counter()
        images, labels = next(batches)
        if on_crops:
            logits = module.net.classify(images)
        else:
            logits = module(module.recipe.augment(images, module._augment_rng))
        optimizer.zero_grad(set_to_none=True)
        loss = module.loss(logits, labels)
        loss.backward()
        optimizer.step()
    return batch_size * steps / (time.perf_counter() - start), crop_seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch-size", type=int, default=default_batch_size())
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--bin-images", type=int, default=100_000)
    args = parser.parse_args()
    module = default_module()
    data = synthetic_bin(args.bin_images)
    before = matmul_gflops()
    on_crops = module.recipe.augment.is_identity
    rate, crop_seconds = train_images_per_s(module, data, args.batch_size, args.steps, on_crops)
    per_step, _ = train_images_per_s(default_module(), data, args.batch_size, args.steps, on_crops=False)
    floored = timed_crops(data, FiveConvNet(ModelConfig(noise_floor=3.0)).normalize)[1]
    limit = max(before, matmul_gflops())  # the machine's speed drifts: the higher of before and after
    flops = training_flops_per_image(module.model_config)
    achieved = rate * flops / 1e9
    print(json.dumps({
        "train_images_per_s": round(rate, 1),
        "training_gflop_per_image": round(flops / 1e9, 4),
        "achieved_gflops": round(achieved, 1),
        "matmul_gflops": round(limit, 1),
        "fraction_of_matmul": round(achieved / limit, 3),
        "trains_on_crops": on_crops,
        "crop_seconds": round(crop_seconds, 2),
        "crop_seconds_noise_floor": round(floored, 2),
        "noise_floor_crop_cost": round(floored / crop_seconds, 3),
        "per_step_normalisation_images_per_s": round(per_step, 1),
        "speedup_over_per_step_normalisation": round(rate / per_step, 3),
        "threads": torch.get_num_threads(),
        "batch_size": args.batch_size,
        "bin_images_in_ram": args.bin_images,
        "bin_ram_mib": round(data.images.nbytes / 2**20, 1),
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "torch": torch.__version__,
        "cpu": platform.processor() or platform.machine(),
    }))


if __name__ == "__main__":
    main()
