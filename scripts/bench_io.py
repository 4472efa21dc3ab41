"""Cost of the datasets' PNG files: decoding and encoding, the package's (OpenCV, libpng) against Pillow's, in one run.

Prints one JSON line:
- ``decode_per_s`` / ``encode_per_s``: images per second, one thread, ``prlearn.files.read_png`` /
  ``png_bytes`` and Pillow's ``Image.open`` / ``Image.save`` (zlib level 1, as the package writes);
- ``pool_decode_per_s``: each decoder in a 4-thread pool, one task per image;
- ``loader_per_s``: the dataset loader (``prlearn.learn.data.read_images``: the package's decoder, 4 threads, a task
  per chunk of images), and ``loader_speedup``: it over Pillow in the pool of one task per image;
- ``decode_speedup`` / ``encode_speedup`` / ``pool_speedup``: the package's rate over Pillow's.

The images are ``--count`` sensor images (``prlearn.render.sensor.SensorModel``, the default crisp
sensor, 16-bit) of a lit disc of random radius in a 64 x 64 frame, as the camera of the quick run
sees an object; ``--dataset DIR`` times a rendered dataset's own files instead.

    python scripts/bench_io.py [--count 3000] [--dataset renders/quick]
"""

from __future__ import annotations

import argparse
import io
import json
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from PIL import Image

from prlearn.files import png_bytes, read_png, write_png
from prlearn.learn.data import read_images
from prlearn.render.sensor import SensorModel


def sensor_images(count: int, size: int = 64, seed: int = 0) -> np.ndarray:
    """``count`` uint16 sensor images [N, size, size] of a disc of radius 3-20 px on a dark sky."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:size, :size] - (size - 1) / 2
    radii = rng.uniform(3, 20, count)
    radiance = (np.hypot(xx, yy)[None] < radii[:, None, None]) * rng.uniform(0.2, 1.0, (count, size, size))
    return SensorModel().apply(radiance, [np.random.default_rng(seed + 1 + i) for i in range(count)])


def rate(function, items) -> float:
    """Items per second of ``function`` over ``items``, one thread."""
    start = time.perf_counter()
    for item in items:
        function(item)
    return len(items) / (time.perf_counter() - start)


def pool_rate(function, items) -> float:
    """Items per second of ``function`` in a 4-thread pool, one task per item."""
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=4) as pool:
        list(pool.map(function, items))
    return len(items) / (time.perf_counter() - start)


def loader_rate(paths: list[Path]) -> float:
    """Images per second of the dataset loader (``prlearn.learn.data.read_images``: 4 threads, chunks of images)."""
    start = time.perf_counter()
    read_images(paths)
    return len(paths) / (time.perf_counter() - start)


def pillow_png(image: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


def pillow_read(path: Path) -> np.ndarray:
    with Image.open(path) as img:
        return np.asarray(img)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=3000)
    parser.add_argument("--dataset", type=Path, default=None, help="time this dataset's crisp PNG files instead")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.dataset is None:
            images = sensor_images(args.count)
            paths = [Path(tmp) / f"{i:05d}.png" for i in range(len(images))]
            for path, image in zip(paths, images):
                write_png(path, image)
        else:
            paths = sorted((args.dataset / "crisp").rglob("*.png"))[: args.count]
            images = np.stack([read_png(p) for p in paths])
        read_png(paths[0]), pillow_read(paths[0])  # first calls load the codecs
        decode = {"package": rate(read_png, paths), "pillow": rate(pillow_read, paths)}
        pool = {"package": pool_rate(read_png, paths), "pillow": pool_rate(pillow_read, paths)}
        loader = loader_rate(paths)
        encode = {"package": rate(png_bytes, images), "pillow": rate(pillow_png, images)}
    print(json.dumps({
        "images": len(paths), "shape": list(images.shape[1:]), "source": str(args.dataset or "sensor model"),
        "decode_per_s": {k: round(v) for k, v in decode.items()},
        "pool_decode_per_s": {k: round(v) for k, v in pool.items()},
        "encode_per_s": {k: round(v) for k, v in encode.items()},
        "loader_per_s": round(loader), "loader_speedup": round(loader / pool["pillow"], 2),
        "decode_speedup": round(decode["package"] / decode["pillow"], 2),
        "pool_speedup": round(pool["package"] / pool["pillow"], 2),
        "encode_speedup": round(encode["package"] / encode["pillow"], 2),
    }))


if __name__ == "__main__":
    main()
