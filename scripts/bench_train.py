"""Training throughput of the default bin network against the machine's matmul limit, in one run.

Prints one JSON line: ``train_images_per_s`` (forward + backward + AdamW step of the
default ``conf/model/five_conv.yaml`` network with the default augmentation and optimiser, at the default
batch size (``data.batch_size`` of ``conf/train.yaml``), 64 x 64 uint16 images held in RAM
as a bin of ``--bin-images`` items and fed through the training DataLoader),
``achieved_gflops`` (3x forward multiply-add FLOPs of the convolutions and FC layers per
image, ``training_flops_per_image``), ``matmul_gflops`` (float32 2048 x 2048 matrix
products on the same threads) and their ratio ``fraction_of_matmul``, plus the peak
resident memory with that bin in RAM.

``network_only_fraction_of_matmul`` is the same ratio for the network alone (forward + backward +
step on crops made beforehand): the ceiling that data loading, augmentation and the input
normalisation inside the graph take their share from.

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

from prlearn.learn.data import BinImages, batch_loader
from prlearn.learn.model import ModelConfig, training_flops_per_image
from prlearn.learn.module import RecognizerModule

CONF = Path(__file__).resolve().parent.parent / "conf"


def matmul_gflops(size: int = 2048, repeats: int = 10) -> float:
    a, b = torch.randn(size, size), torch.randn(size, size)
    for _ in range(3):
        a @ b
    start = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2.0 * size**3 * repeats / (time.perf_counter() - start) / 1e9


def default_batch_size() -> int:
    return int(yaml.safe_load((CONF / "train.yaml").read_text())["data"]["batch_size"])


def default_module() -> RecognizerModule:
    model = yaml.safe_load((CONF / "model" / "five_conv.yaml").read_text())
    recipe = yaml.safe_load((CONF / "optim" / "default.yaml").read_text())
    return RecognizerModule(ModelConfig.from_dict(model).as_dict(), recipe, [str(i) for i in range(14)], 0)


def synthetic_bin(count: int, seed: int = 0) -> BinImages:
    """``count`` 64 x 64 uint16 images in RAM (a noisy blob each), as the data module holds a bin."""
    rng = np.random.default_rng(seed)
    images = rng.integers(92, 109, (count, 64, 64), dtype=np.uint16)  # bias + read noise, no float copy
    images[:, 20:44, 24:40] += rng.integers(5000, 40000, (count, 1, 1), dtype=np.uint16)
    zeros = np.zeros(count)
    return BinImages(paths=[Path("synthetic.png")] * count, labels=rng.integers(0, 14, count), phase_deg=zeros,
                     extent_px=zeros, objects=zeros, sensors=zeros, bins=zeros, images=images)


def train_images_per_s(module: RecognizerModule, data: BinImages, batch_size: int, steps: int) -> float:
    optimizer = module.make_optimizer()
    loader = batch_loader(data, batch_size, shuffle=True)
    batches = (batch for _ in range(steps + 5) for batch in loader)  # as many epochs as the steps need
    module.train()
    for step in range(steps + 5):
        if step == 5:
            start = time.perf_counter()
        images, labels = next(batches)
        batch = module.recipe.augment(images, module._augment_rng)
        optimizer.zero_grad(set_to_none=True)
        loss = module.loss(module(batch), labels)
        loss.backward()
        optimizer.step()
    return batch_size * steps / (time.perf_counter() - start)


def network_images_per_s(module: RecognizerModule, data: BinImages, batch_size: int, steps: int) -> float:
    """As :func:`train_images_per_s` on crops made beforehand: the convolutions, FC layers and optimiser alone,
    without data loading, augmentation and input normalisation (the part the FLOP count covers)."""
    optimizer = module.make_optimizer()
    images, labels = next(iter(batch_loader(data, batch_size, shuffle=True)))
    with torch.no_grad():
        crops = module.net.normalize(images).contiguous(memory_format=torch.channels_last)
    module.train()
    for step in range(steps + 5):
        if step == 5:
            start = time.perf_counter()
        optimizer.zero_grad(set_to_none=True)
        loss = module.loss(module.net.head(module.net.features(crops)), labels)
        loss.backward()
        optimizer.step()
    return batch_size * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch-size", type=int, default=default_batch_size())
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--bin-images", type=int, default=100_000)
    args = parser.parse_args()
    module = default_module()
    data = synthetic_bin(args.bin_images)
    limit = matmul_gflops()
    rate = train_images_per_s(module, data, args.batch_size, args.steps)
    flops = training_flops_per_image(module.model_config)
    achieved = rate * flops / 1e9
    network = network_images_per_s(module, data, args.batch_size, args.steps) * flops / 1e9
    print(json.dumps({
        "train_images_per_s": round(rate, 1),
        "training_gflop_per_image": round(flops / 1e9, 4),
        "achieved_gflops": round(achieved, 1),
        "matmul_gflops": round(limit, 1),
        "fraction_of_matmul": round(achieved / limit, 3),
        "network_only_fraction_of_matmul": round(network / limit, 3),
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
