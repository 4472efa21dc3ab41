"""Render throughput of one shard against ``--shards`` shards rendering at once, in one run.

The same dataset is written twice into temporary roots: once by one process (``shard=0
num_shards=1``) and once by ``--shards`` processes started together (``shard=k
num_shards=n``, as a Hydra launcher starts them). Each process imports and compiles before a
common start signal, so the figure is the steady-state rate a long sharded job sees, not
Python's start-up. Prints one JSON line: images/s of each, their ``ratio``, and whether the
two datasets are byte-identical (every PNG and the manifest).

    python scripts/bench_shards.py [--shards 2] [--images-per-object-per-bin 40]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
import os
import platform
import queue
import sys
import tempfile
import time
from pathlib import Path


def _spec(root: Path, images: int, variant: str):
    from prlearn.render import DatasetSpec

    return DatasetSpec(name="bench", root=root, images_per_object_per_bin=images, variant=variant)


def _render_shard(root: str, images: int, variant: str, shard: int, shards: int, threads: int, start, done) -> None:
    """One shard's process: warm up (imports, scenes, kernels) on a throw-away dataset, wait, render."""
    from prlearn.render import render_dataset, use_variant
    from prlearn.tasks.render import set_render_threads

    variant = use_variant(variant)
    set_render_threads(threads or None)
    warm = Path(root) / f"warm{shard}"
    render_dataset(_spec(warm, 1, variant), progress=False)
    start.wait()
    cpu = time.process_time()
    render_dataset(_spec(Path(root), images, variant), shard=shard, num_shards=shards, progress=False)
    done.put((time.perf_counter(), time.process_time() - cpu))


def _timed(root: Path, images: int, variant: str, shards: int, threads: int) -> tuple[float, float]:
    """Seconds from the common start to the last shard's end, and the CPU seconds of all shards."""
    ctx = mp.get_context("spawn")
    start, done = ctx.Event(), ctx.Queue()
    workers = [ctx.Process(target=_render_shard, args=(str(root), images, variant, k, shards, threads, start, done))
               for k in range(shards)]
    for w in workers:
        w.start()
    time.sleep(0.5)
    while any(not (root / f"warm{k}" / "bench" / "manifest.csv").exists() for k in range(shards)):
        time.sleep(0.2)
    began = time.perf_counter()
    start.set()
    ends = []
    while len(ends) < shards:
        try:
            ends.append(done.get(timeout=5))
        except queue.Empty:
            if any(w.exitcode for w in workers):
                sys.exit(f"a shard process failed (exit codes {[w.exitcode for w in workers]})")
    for w in workers:
        w.join()
    return max(end for end, _ in ends) - began, sum(cpu for _, cpu in ends)


def _digest(folder: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        if p.is_file() and (p.suffix == ".png" or p.name == "manifest.csv"):
            h.update(str(p.relative_to(folder)).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shards", type=int, default=2)
    parser.add_argument("--images-per-object-per-bin", type=int, default=40)
    parser.add_argument("--variant", default="auto")
    parser.add_argument("--shard-threads", type=int, default=0,
                        help="Dr.Jit threads per shard process (0: render.py's default, the usable cores)")
    args = parser.parse_args()

    from prlearn.render import resolve_variant

    variant = resolve_variant(args.variant)
    with tempfile.TemporaryDirectory() as one, tempfile.TemporaryDirectory() as many:
        (single, single_cpu) = _timed(Path(one), args.images_per_object_per_bin, variant, 1, 0)
        (sharded, sharded_cpu) = _timed(Path(many), args.images_per_object_per_bin, variant, args.shards,
                                        args.shard_threads)
        images = sum(1 for _ in (Path(one) / "bench").rglob("*.png")) // 4
        identical = _digest(Path(one) / "bench") == _digest(Path(many) / "bench")

    print(json.dumps({
        "benchmark": "shards",
        "variant": variant,
        "images": images,
        "shards": args.shards,
        "one_shard_images_per_s": round(images / single, 1),
        "sharded_images_per_s": round(images / sharded, 1),
        "ratio": round(single / sharded, 2),
        "one_shard_cores_busy": round(single_cpu / single, 2),
        "sharded_cores_busy": round(sharded_cpu / sharded, 2),
        "shard_threads": args.shard_threads or "default",
        "identical": identical,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": sys.version.split()[0]},
    }))


if __name__ == "__main__":
    main()
