"""Training throughput of Lightning DDP (CPU, gloo) against one process, in one run.

The default bin network and recipe train for ``--steps`` steps of ``--batch-size`` crops per
process on a synthetic bin in RAM (``bench_train.synthetic_bin``), through a Lightning
Trainer as ``scripts/train.py`` builds it: once with one process, once with ``--devices``
processes (``strategy=ddp``, Lightning's launcher; it sets each process's torch threads to
cores / processes). Prints one JSON line: images/s of each (all ranks together, steps after
the first ``--warmup``), and their ``ratio``.

    python scripts/bench_ddp.py [--devices 2] [--steps 120] [--batch-size 64]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import lightning as L
import torch

from prlearn.learn.data import CropImages, CropSource, batch_loader

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_train import default_batch_size, default_module, synthetic_bin  # noqa: E402


class SyntheticCrops(CropSource):
    """A bin of synthetic images served as crops (the data path of a recipe without augmentation)."""

    def __init__(self, images: int, batch_size: int):
        super().__init__()
        self.data, self.batch_size = synthetic_bin(images), batch_size

    def train_dataloader(self):
        return batch_loader(CropImages.of(self.data, self.normalize), self.batch_size, shuffle=True)


class StepClock(L.Callback):
    """Wall time from the start of step ``warmup`` to the end of training."""

    def __init__(self, warmup: int):
        self.warmup, self.start, self.seconds = warmup, None, None

    def on_train_batch_start(self, trainer, module, batch, batch_idx):
        if trainer.global_step == self.warmup:
            trainer.strategy.barrier()
            self.start = time.perf_counter()

    def on_train_end(self, trainer, module):
        trainer.strategy.barrier()
        self.seconds = time.perf_counter() - self.start


def images_per_s(devices: int, steps: int, warmup: int, batch_size: int) -> float | None:
    """All ranks' training images/s (None on ranks other than zero)."""
    clock = StepClock(warmup)
    trainer = L.Trainer(accelerator="cpu", devices=devices, strategy="ddp" if devices > 1 else "auto",
                        max_steps=steps + warmup, logger=False, enable_checkpointing=False,
                        enable_progress_bar=False, enable_model_summary=False, callbacks=[clock])
    L.seed_everything(0, verbose=False)
    trainer.fit(default_module(), datamodule=SyntheticCrops(batch_size * (steps + warmup), batch_size))
    if not trainer.is_global_zero:
        return None
    return steps * batch_size * trainer.world_size / clock.seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--devices", type=int, default=2)
    parser.add_argument("--steps", type=int, default=120)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--batch-size", type=int, default=default_batch_size())
    parser.add_argument("--only", type=int, default=0, help="measure this many processes alone (internal)")
    args = parser.parse_args()
    if args.only:  # the DDP run in its own process tree: Lightning's launcher starts this script again per rank
        rate = images_per_s(args.only, args.steps, args.warmup, args.batch_size)
        if rate is not None:
            print(json.dumps({"images_per_s": rate}))
        return

    single = images_per_s(1, args.steps, args.warmup, args.batch_size)
    single_threads = torch.get_num_threads()
    command = [sys.executable, __file__, "--only", str(args.devices), "--steps", str(args.steps),
               "--warmup", str(args.warmup), "--batch-size", str(args.batch_size)]
    out = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    ddp = json.loads(out.strip().splitlines()[-1])["images_per_s"]
    print(json.dumps({
        "benchmark": "ddp",
        "single_process_images_per_s": round(single, 1),
        "single_process_threads": single_threads,
        "ddp_processes": args.devices,
        "ddp_images_per_s": round(ddp, 1),
        "ratio": round(ddp / single, 2),
        "batch_size_per_process": args.batch_size,
        "steps": args.steps,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0]},
    }))


if __name__ == "__main__":
    main()
